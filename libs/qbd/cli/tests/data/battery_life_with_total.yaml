# battery_life.yaml with a mixture total but no components: refused (total applies to mixtures).
data: battery_life.csv
total: 100
factors:
  - {column: material, type: categorical, levels: [M1, M2, M3]}
  - {column: temperature_f, low: 15, high: 125}
responses:
  - column: life_h
    model: "x1,x2,x1x2"
