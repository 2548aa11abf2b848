# Cornell (2002), "Experiments with Mixtures", 3rd ed., sec. 2.7: yarn elongation of
# polyethylene, polystyrene and polypropylene blends on the {3, 2} simplex lattice.
data: yarn_elongation.csv
components:
  - {column: polyethylene, lower: 0, upper: 1}
  - {column: polystyrene, lower: 0, upper: 1}
  - {column: polypropylene, lower: 0, upper: 1}
responses:
  - column: elongation
    model: quadratic   # Scheffé quadratic
