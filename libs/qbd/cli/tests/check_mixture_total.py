#!/usr/bin/env python3
"""Test of a mixture study's `total:` (the equation in original units): the fit's
original-unit equation, evaluated at amounts a_i = total x_i, equals the pseudocomponent
model's prediction at the blend x (relative 1e-10; the JSON carries 12 significant digits),
and every coefficient of degree m is the actual-fraction coefficient divided by total^m.

Usage: check_mixture_total.py BLENDSIM_QBD STUDY_YAML   (exit 0 = pass)
"""
import json
import subprocess
import sys

# Blends (fractions) inside the region polyethylene >= 0.1 of yarn_elongation_percent.yaml.
POINTS = [(0.55, 0.0, 0.45), (0.1, 0.9, 0.0), (1.0 / 3, 1.0 / 3, 1.0 / 3), (0.7, 0.2, 0.1),
          (0.25, 0.05, 0.7)]


def main():
    exe, study = sys.argv[1], sys.argv[2]
    args = [exe, "qbd", "fit", "--study", study, "--json"]
    for p in POINTS:
        args += ["--predict", ",".join(repr(v) for v in p)]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    fit = json.loads(out)["fits"][0]
    total = fit["total"]
    equation = fit["original_units_equation"]
    fractions = {row["term"]: row["coefficient"] for row in fit["actual_equation"]}
    failures = []
    for row in equation:
        degree = sum(row["powers"])
        want = fractions[row["term"]] / total**degree
        if abs(row["coefficient"] - want) > 1e-10 * max(1.0, abs(want)):
            failures.append(f"{row['term']}: {row['coefficient']} != {want}")
    for point, prediction in zip(POINTS, fit["predictions"]):
        amounts = [total * v for v in point]
        value = 0.0
        for row in equation:
            term = row["coefficient"]
            for a, power in zip(amounts, row["powers"]):
                term *= a**power
            value += term
        if abs(value - prediction["mean"]) > 1e-10 * max(1.0, abs(prediction["mean"])):
            failures.append(f"at {point}: equation {value} != prediction {prediction['mean']}")
    if len(fit["predictions"]) != len(POINTS):
        failures.append(f"{len(fit['predictions'])} predictions for {len(POINTS)} points")
    for f in failures:
        print("FAIL:", f)
    if failures:
        return 1
    print(f"ok: {len(equation)} coefficients, {len(POINTS)} points, total {total}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
