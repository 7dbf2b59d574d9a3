#!/usr/bin/python3
"""Validates the shipped scene and plan files against schemas/*.schema.json (JSON Schema 2020-12).

Checks:
  * each schemas/*.schema.json is itself a valid draft 2020-12 schema;
  * examples/scenes/*.json and tests/data/io/good-*scene*.json are valid scenes;
  * examples/plans/**/*.json and tests/data/io/good-*plan*.json are valid plans;
  * every tests/data/io/bad-*.json is listed in tests/data/io/fixtures.json;
  * each fixture marked "schema": true is rejected by its schema, at the loader's JSON path or at
    a value enclosing it;
  * each fixture marked "schema": false that is valid JSON is accepted by its schema (so the mark
    is accurate: the loader alone catches it, e.g. duplicate ids).

Usage: /usr/bin/python3 tests/data/io/validate_schemas.py [SOURCE_DIR]
SOURCE_DIR defaults to the repository holding this script. Exits 0 when every check passes.
Needs the jsonschema module (Debian package python3-jsonschema).
"""

import json
import pathlib
import sys

try:
    import jsonschema
except ImportError:
    print("validate_schemas: the Python module jsonschema is missing (Debian: apt-get install python3-jsonschema)")
    sys.exit(2)


def load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def json_path(error):
    """The JSONPath ("$.a[0].b") of a schema error's instance."""
    out = "$"
    for part in error.absolute_path:
        out += f"[{part}]" if isinstance(part, int) else f".{part}"
    return out


def main(argv):
    root = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(__file__).resolve().parents[3]
    data = root / "tests" / "data" / "io"
    passed = 0
    failed = 0

    def report(ok, what):
        nonlocal passed, failed
        if ok:
            passed += 1
        else:
            failed += 1
            print("FAIL " + what)

    # Every schema the project ships must itself be a valid draft 2020-12 schema.
    for path in sorted((root / "schemas").glob("*.schema.json")):
        try:
            jsonschema.Draft202012Validator.check_schema(load_json(path))
            report(True, "")
        except (ValueError, jsonschema.exceptions.SchemaError) as e:
            report(False, f"{path}: not a valid draft 2020-12 schema: {e}")

    validators = {}
    for kind in ("scene", "plan"):
        schema = load_json(root / "schemas" / f"{kind}.schema.json")
        jsonschema.Draft202012Validator.check_schema(schema)
        validators[kind] = jsonschema.Draft202012Validator(schema)

    def errors_of(kind, path):
        return sorted(validators[kind].iter_errors(load_json(path)), key=lambda e: list(e.absolute_path))

    good = [("scene", p) for p in sorted((root / "examples" / "scenes").glob("*.json"))]
    good += [("plan", p) for p in sorted((root / "examples" / "plans").glob("**/*.json"))]
    good += [("scene", p) for p in sorted(data.glob("good-*scene*.json"))]
    good += [("plan", p) for p in sorted(data.glob("good-*plan*.json"))]
    for kind, path in good:
        try:
            errs = errors_of(kind, path)
        except ValueError as e:
            report(False, f"{path}: not valid JSON: {e}")
            continue
        detail = "; ".join(f"{'/'.join(map(str, e.absolute_path)) or '$'}: {e.message}" for e in errs[:3])
        report(not errs, f"{path}: expected a valid {kind}, schema says: {detail}")

    manifest = load_json(data / "fixtures.json")["fixtures"]
    listed = {f["file"] for f in manifest}
    for path in sorted(data.glob("bad-*.json")):
        report(path.name in listed, f"{path}: not listed in fixtures.json")

    for fixture in manifest:
        path = data / fixture["file"]
        kind = fixture["kind"]
        try:
            errs = errors_of(kind, path)
        except ValueError:
            # Not JSON at all: no schema can say anything; the loader's test covers it.
            report(not fixture["schema"], f"{path}: invalid JSON cannot be marked as a schema rejection")
            continue
        if fixture["schema"]:
            # The schema must reject it at the loader's path or at an enclosing value.
            at = [json_path(e) for e in errs]
            ok = any(fixture["json_path"] == a or fixture["json_path"].startswith(a + ".")
                     or fixture["json_path"].startswith(a + "[") for a in at)
            report(ok, f"{path}: expected the {kind} schema to reject it at {fixture['json_path']} "
                       f"({fixture['expected']}); schema errors at: {', '.join(at) or 'none'}")
        else:
            detail = "; ".join(e.message for e in errs[:3])
            report(not errs, f"{path}: marked as not schema-expressible, but the schema rejects it: {detail}")

    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
