"""Figure text is drawn as meant (issue 14 item 28): matplotlib draws a "^" outside mathtext
($...$) literally, so tau_q_pdf.png's title showed "τ^−β". Every string passed to a title,
label or text call of the figure modules must keep its exponents inside $...$."""

import ast
import os
import unittest

kModules = [os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "rods_analysis", name)
            for name in ("figures.py", "picture.py")]
kTextCalls = {"set_title", "set_xlabel", "set_ylabel", "suptitle", "text", "annotate", "set_label"}


def literal_text(node):
    """The constant parts of a string or f-string expression ({} for each placeholder)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(literal_text(v) if isinstance(v, ast.Constant) else "{}" for v in node.values)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return literal_text(node.left) + literal_text(node.right)
    return ""


def carets_outside_mathtext(text):
    outside = text.split("$")[::2]  # the parts between pairs of $
    return sum(part.count("^") for part in outside)


class FigureTextTest(unittest.TestCase):
    def test_exponents_are_mathtext(self):
        for path in kModules:
            with open(path, encoding="utf-8") as f:
                tree = ast.parse(f.read())
            for call in ast.walk(tree):
                if not isinstance(call, ast.Call):
                    continue
                name = getattr(call.func, "attr", getattr(call.func, "id", ""))
                texts = [a for a in call.args if name in kTextCalls]
                texts += [k.value for k in call.keywords if k.arg == "label"]
                for node in texts:
                    text = literal_text(node)
                    self.assertEqual(carets_outside_mathtext(text), 0,
                                     f"{os.path.basename(path)}:{call.lineno}: {text!r} draws '^' literally; "
                                     "write the exponent as mathtext, e.g. $\\tau^{-\\beta}$")


if __name__ == "__main__":
    unittest.main()
