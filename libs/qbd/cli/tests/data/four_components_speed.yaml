# A figure test's data, no reference statistics: the simplex-centroid design in four components
# crossed with a two-level process factor (`qbd design --type simplex-centroid --factors 4
# --process speed:10:20`), y = 10 a + 12 b + 8 c + 15 d + 20 ab - 5 cd + 2 a z (z the coded
# speed) plus N(0, 0.3^2) noise from Python's random.seed(1), rounded to 3 decimals.
data: four_components_speed.csv
components:
  - {column: a}
  - {column: b}
  - {column: c}
  - {column: d}
factors:
  - {column: speed, low: 10, high: 20}
responses:
  - {column: y, model: quadratic}
