#!/usr/bin/env python3
"""Writes a libFuzzer seed corpus: one file per "send" of proto/golden/*.jsonl, plus
server/fuzz/corpus/. Usage: seed_corpus.py GOLDEN_DIR EXTRA_DIR OUT_DIR"""
import json
import os
import shutil
import sys

golden, extra, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
n = 0
for name in sorted(os.listdir(golden)):
    if not name.endswith(".jsonl"):
        continue
    with open(os.path.join(golden, name), encoding="utf-8") as f:
        for k, line in enumerate(f):
            if not line.strip():
                continue
            send = json.loads(line)["send"]
            text = send if isinstance(send, str) else json.dumps(send, separators=(",", ":"))
            with open(os.path.join(out, f"{name[:-6]}-{k:03d}"), "w", encoding="utf-8") as o:
                o.write("\n" + text + "\n")
            n += 1
for name in sorted(os.listdir(extra)):
    shutil.copy(os.path.join(extra, name), os.path.join(out, name))
    n += 1
print(f"{n} seeds in {out}")
