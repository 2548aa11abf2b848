# Cornell's yarn elongation (yarn_elongation.yaml) with polyethylene shifted to 10..100 % of the
# blend (yarn_elongation_shifted.csv: x1 = 0.1 + 0.9 x1', the same pseudocomponent model) and the
# blend given in percent: total 100, so the equation is also printed in amounts a_i = 100 x_i.
data: yarn_elongation_shifted.csv
total: 100
components:
  - {column: polyethylene, lower: 0.1, upper: 1}
  - {column: polystyrene, lower: 0, upper: 1}
  - {column: polypropylene, lower: 0, upper: 1}
responses:
  - column: elongation
    model: quadratic   # Scheffé quadratic
