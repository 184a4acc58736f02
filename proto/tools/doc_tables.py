#!/usr/bin/env python3
"""Print the Params and Result tables of PROTOCOL.md from proto/methods/*.json.

The JSON files are the one description of each method; PROTOCOL.md must document every param and
result field they declare, with the same type and required-ness (tests/proto checks it). After
editing a method file, run

    python3 proto/tools/doc_tables.py set        # one method
    python3 proto/tools/doc_tables.py            # all methods and notifications

and paste the tables into PROTOCOL.md, then improve the descriptions by hand if needed.
The flattening and the type names here must match tests/proto/protocol_doc_test.cpp and
describe_type() in proto/src/schema.cpp.
"""
import json
import pathlib
import sys

PROTO = pathlib.Path(__file__).resolve().parent.parent


def describe_type(schema):
    types = schema.get("type")
    if types is None:
        return "any"
    if isinstance(types, str):
        types = [types]
    texts = []
    for t in types:
        items = schema.get("items")
        if t == "array" and isinstance(items, dict) and "type" in items:
            texts.append("array of " + describe_type(items))
        else:
            texts.append(t)
    return " or ".join(texts)


def rows(schema, prefix=""):
    """(path, schema, required) for every documented field, in file order."""
    required = set(schema.get("required", []))
    for name, prop in schema.get("properties", {}).items():
        path = prefix + name
        yield path, prop, name in required
        yield from nested_rows(prop, path)


def nested_rows(prop, path):
    if prop.get("properties"):
        yield from rows(prop, path + ".")
    extra = prop.get("additionalProperties")
    if isinstance(extra, dict):
        yield path + ".*", extra, False
        yield from nested_rows(extra, path + ".*")
    items = prop.get("items")
    if isinstance(items, dict) and items.get("properties"):
        yield from rows(items, path + "[].")


def description(prop):
    text = prop.get("description", "")
    enum = prop.get("enum") or prop.get("items", {}).get("enum")
    if enum and not all(f"`{v}`" in text for v in enum):
        text += " One of " + ", ".join(f"`{v}`" for v in enum) + "."
    if "default" in prop and "default `" not in text.lower():
        text += " Default `" + json.dumps(prop["default"]) + "`."
    return text.replace("|", "\\|")


def table(schema):
    lines = ["| Name | Type | Required | Description |", "|---|---|---|---|"]
    for path, prop, required in rows(schema):
        lines.append(f"| `{path}` | {describe_type(prop)} | {'yes' if required else 'no'} | "
                     f"{description(prop)} |")
    return "\n".join(lines) if len(lines) > 2 else "none."


def main(names):
    files = sorted((PROTO / "methods").glob("*.json")) + sorted(
        (PROTO / "notifications").glob("*.json"))
    for path in files:
        doc = json.loads(path.read_text())
        if names and doc["name"] not in names:
            continue
        print(f"### `{doc['name']}`\n")
        print("**Params**\n")
        print(table(doc["params"]) + "\n")
        if "result" in doc:
            print("**Result**\n")
            print(table(doc["result"]) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
