#!/usr/bin/env python3
"""Test of `qbd schema` and the study reader's value ranges: the schema is valid JSON Schema
(draft 2020-12), every study file in the repository validates (the deliberately bad ones do
not), and each kind of range the reader refuses is refused by the schema too, the reader naming
the field path and the allowed range (exit code 3).

Usage: check_study_schema.py BLENDSIM_QBD SOURCE_DIR   (exit 0 = pass)

A study file without `data:` (labelled_study.yaml) is used with DATA.csv on the command line;
it is validated with that data added, as the reader sees it.
"""
import copy
import json
import pathlib
import re
import subprocess
import sys
import tempfile

import jsonschema
import yaml

# Files that are meant to be refused (a misspelt field), with the path the schema names.
BAD = {"bad_blocks.yaml": "blocks", "misspelt_component.yaml": "components/1"}


def errors(validator, doc):
    return sorted(("/".join(str(p) for p in e.absolute_path), e.message)
                  for e in validator.iter_errors(doc))


def study_files(source):
    files = []
    for path in sorted(source.rglob("*.yaml")):
        if "build" in path.parts or ".git" in path.parts:
            continue
        doc = yaml.safe_load(path.read_text())
        if isinstance(doc, dict) and "responses" in doc:
            files.append(path)
    return files


def main():
    exe, source = sys.argv[1], pathlib.Path(sys.argv[2])
    schema = json.loads(subprocess.run([exe, "qbd", "schema"], check=True, capture_output=True,
                                       text=True).stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    failures = []

    files = study_files(source)
    if len(files) < 8:
        failures.append(f"only {len(files)} study files found under {source}")
    for path in files:
        doc = yaml.safe_load(path.read_text())
        doc.setdefault("data", "DATA.csv")
        found = errors(validator, doc)
        if path.name in BAD:
            if not any(w == BAD[path.name] for w, _ in found):
                failures.append(f"{path.name}: not refused at {BAD[path.name]}: {found}")
            continue
        for where, message in found:
            failures.append(f"{path}: {where or '(top)'}: {message}")

    # Each kind of range: (edit of the battery-life study, reader message regex, schema path).
    base_path = source / "libs/qbd/cli/tests/data/battery_life.yaml"
    base = yaml.safe_load(base_path.read_text())
    base["data"] = str(base_path.parent / base["data"])

    def factor(i, **kv):
        def edit(d):
            d["factors"][i].update(kv)
            for k, v in list(kv.items()):
                if v is None:
                    del d["factors"][i][k]
        return edit

    def desirability(**kv):
        return lambda d: d["responses"][0]["desirability"].update(kv)

    cases = [
        ("weight below its minimum", desirability(weight=0),
         r"responses\[0\]\.desirability\.weight must be in \[0\.1, 10\], got 0", True),
        ("importance above its maximum", desirability(importance=6),
         r"responses\[0\]\.desirability\.importance must be in \[1, 5\], got 6", True),
        ("goal not an allowed value", desirability(goal="maximise"),
         r"responses\[0\]\.desirability\.goal must be one of maximize, max, minimize, min, "
         r"target, range, in_range, got 'maximise'", True),
        ("desirability limits not ordered", desirability(lower=170),
         r"responses\[0\]\.desirability\.upper must be > lower \(170\), got 160", False),
        ("specification limits not ordered",
         lambda d: d["responses"][0]["specification"].update(upper=50),
         r"responses\[0\]\.specification\.upper must be > lower \(100\), got 50", False),
        ("high not above low", factor(1, high=10),
         r"factors\[1\]\.high must be > low \(15\), got 10", False),
        ("one level", factor(0, levels=["M1"]),
         r"factors\[0\]\.levels must list 2 to 10 names, got 1", True),
        ("eleven levels", factor(0, levels=[f"L{i}" for i in range(11)]),
         r"factors\[0\]\.levels must list 2 to 10 names, got 11", True),
        ("repeated level", factor(0, levels=["M1", "M2", "M1"]),
         r"factors\[0\]\.levels must be unique: 'M1' is listed twice", True),
        ("empty level name", factor(0, levels=["M1", ""]),
         r"factors\[0\]\.levels\[1\] must not be empty", True),
        ("unknown factor type", factor(0, type="qualitative"),
         r"factors\[0\]\.type must be one of numeric, categorical, got 'qualitative'", True),
        ("categorical without levels", factor(0, levels=None),
         r"factors\[0\]\.levels is missing \(type: categorical\)", True),
        ("categorical with low", factor(0, low=1),
         r"factors\[0\]\.low does not apply with type: categorical", True),
        ("numeric without high", factor(1, high=None),
         r"factors\[1\]\.high is missing", True),
        ("fixed level not a level", factor(0, fixed="M9"),
         r"factors\[0\]\.fixed must be one of the levels M1, M2, M3, got 'M9'", False),
        ("no responses", lambda d: d.update(responses=[]),
         r"responses must list at least 1 entries, got 0", True),
        ("empty data", lambda d: d.update(data=""), r"data must not be empty", True),
    ]
    components = yaml.safe_load(
        (source / "libs/qbd/cli/tests/data/yarn_elongation.yaml").read_text())
    components["data"] = str(source / "libs/qbd/cli/tests/data" / components["data"])

    def component(**kv):
        return lambda d: d["components"][1].update(kv)

    component_cases = [
        ("component upper above 1", component(upper=1.5),
         r"components\[1\]\.upper must be in \(0, 1\], got 1\.5", True),
        ("component lower of 1", component(lower=1),
         r"components\[1\]\.lower must be in \[0, 1\), got 1", True),
        ("component bounds not ordered", component(lower=0.6, upper=0.4),
         r"components\[1\]\.upper must be > lower \(0\.6\), got 0\.4", False),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for start, group in ((base, cases), (components, component_cases)):
            for name, edit, want, schema_refuses in group:
                doc = copy.deepcopy(start)
                edit(doc)
                path = pathlib.Path(tmp) / "study.yaml"
                path.write_text(yaml.safe_dump(doc))
                run = subprocess.run([exe, "qbd", "fit", "--study", str(path)],
                                     capture_output=True, text=True)
                if run.returncode != 3 or not re.search(want, run.stderr):
                    failures.append(f"{name}: reader exit {run.returncode}, stderr "
                                    f"{run.stderr.strip()!r}, want /{want}/")
                refused = bool(errors(validator, doc))
                if schema_refuses and not refused:
                    failures.append(f"{name}: the schema accepts it")
    for f in failures:
        print(f)
    print(f"study schema: {len(files)} study files, {len(cases) + len(component_cases)} range "
          f"cases, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
