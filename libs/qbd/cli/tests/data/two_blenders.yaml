# A synthetic CLI fixture (not measured data): a 3^2 factorial in fill level and speed, centre
# duplicated, run in two blender types; y = 50 + 5a + 3b - 2ab + 4a^2 in A, 45 + 2a + 6b + ab
# - 3b^2 in B (a, b coded) plus a fixed perturbation 0.3 ((7 run mod 5) - 2). The model
# interacts every term with the blender, so each level's mean equation is the quadratic fitted
# to that level's runs alone (two_blenders_b.csv holds blender B's runs).
data: two_blenders.csv
factors:
  - {column: fill_pct, low: 20, high: 60}
  - {column: speed_rpm, low: 15, high: 25}
  - {column: blender, type: categorical, levels: [A, B]}
responses:
  - column: y
    model: "x1,x2,x1x2,x1^2,x2^2,x3,x1x3,x2x3,x1x2x3,x1^2x3,x2^2x3"
    specification: {lower: 44, upper: 52}
    desirability: {goal: target, lower: 44, target: 48, upper: 52}
