#!/usr/bin/python3
"""Summary line per probe run (analysis/CALIBRATION.md): window t >= max(t_end/2, 20)."""
import sys, numpy as np
import os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from rods_analysis import reader
for d in sys.argv[1:]:
    try:
        with reader.open_run(d) as run:
            names = run.observable_names()
            q = run.observable('Q'); t = q.time; Q = q.value
            if len(t) == 0: print(d, 'empty'); continue
            tend = t[-1]; w = t >= max(tend/2, 20) if tend > 40 else t >= tend/2
            def avg(n):
                s = run.observable(n); return np.mean(s.value[w[:len(s.value)]]) if len(s.value) else float('nan')
            N = avg('n_rods') if 'n_rods' in names else float('nan')
            nc = run.observable('n_columns').value[w] if 'n_columns' in names else np.array([np.nan])
            sxx = [n for n in names if 'sigma' in n]
            out = f"{d}: t={tend:.1f} Q={Q[w].mean():.4f} 1-Q={1-Q[w].mean():.2e} q10={np.percentile(Q[w],10):.4f} fQ<.9={np.mean(Q[w]<0.9):.2f} N={N:.0f} Nc={np.nanmean(nc):.2f}[{np.nanmin(nc):.0f},{np.nanmax(nc):.0f}]"
            for n in ('sigma_paper_xx','sigma_paper_zz'):
                if n in names: out += f" P{n[-2]}={-avg(n):.1f}"
            print(out)
    except Exception as e:
        print(d, 'ERR', e)
