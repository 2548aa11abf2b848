# A study file with a misspelt field (uper): the reader names its path and the nearest field.
data: yarn_elongation.csv
components:
  - {column: polyethylene, lower: 0, upper: 1}
  - {column: polystyrene, lower: 0, uper: 1}
  - {column: polypropylene, lower: 0, upper: 1}
responses:
  - column: elongation
    model: quadratic   # Scheffé quadratic
