#!/usr/bin/env python3
"""proto/tools/doc_tables.py prints the tables PROTOCOL.md must hold: its names, types and
required-ness agree with the tables in PROTOCOL.md (which protocol_doc_test.cpp checks against
the C++ codec), so the tool and the C++ check cannot drift apart."""
import json
import os
import pathlib
import re
import sys
import unittest

PROTO = pathlib.Path(os.environ.get("RODS_PROTO_DIR",
                                    pathlib.Path(__file__).resolve().parents[2] / "proto"))
sys.path.insert(0, str(PROTO / "tools"))
import doc_tables  # noqa: E402


def documented_rows(markdown, name, block):
    """(name, type, required) of the rows of the **Params**/**Result** table of ### `name`."""
    section = re.search(r"^### `" + re.escape(name) + r"`\n(.*?)(?=^### |^## |\Z)", markdown,
                        re.S | re.M)
    assert section, f"no section for {name}"
    table = re.search(r"^\*\*" + block + r"\*\*\n\n(.*?)(?:\n\n|\Z)", section.group(1), re.S | re.M)
    assert table, f"no {block} block for {name}"
    rows = []
    for line in table.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0] not in ("Name",) and not cells[0].startswith("---"):
            rows.append((cells[0].strip("`"), cells[1], cells[2]))
    return rows


class DocTablesTool(unittest.TestCase):
    def test_tool_tables_match_protocol_md(self):
        markdown = (PROTO / "PROTOCOL.md").read_text(encoding="utf-8")
        files = sorted((PROTO / "methods").glob("*.json")) + sorted(
            (PROTO / "notifications").glob("*.json"))
        self.assertGreater(len(files), 10)
        for path in files:
            doc = json.loads(path.read_text())
            blocks = [("Params", doc["params"])] + ([("Result", doc["result"])]
                                                    if "result" in doc else [])
            for block, schema in blocks:
                expected = [(p, doc_tables.describe_type(s), "yes" if r else "no")
                            for p, s, r in doc_tables.rows(schema)]
                with self.subTest(method=doc["name"], block=block):
                    self.assertEqual(sorted(documented_rows(markdown, doc["name"], block)),
                                     sorted(expected))

    def test_type_names(self):
        self.assertEqual(doc_tables.describe_type({"type": ["number", "null"]}), "number or null")
        self.assertEqual(doc_tables.describe_type({"type": "array", "items": {"type": "string"}}),
                         "array of string")
        self.assertEqual(doc_tables.describe_type({}), "any")


if __name__ == "__main__":
    unittest.main()
