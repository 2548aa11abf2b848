# Montgomery, "Design and Analysis of Experiments", Example 5.1 (Table 5.1): battery life [h]
# for three plate materials at 15, 70 and 125 F, four batteries per cell. Material is
# categorical (effect coded); temperature numeric with a square, which spans the same two
# df as a categorical temperature (three levels).
data: battery_life.csv
factors:
  - {column: material, type: categorical, levels: [M1, M2, M3]}
  - {column: temperature_f, low: 15, high: 125}
responses:
  - column: life_h
    model: "x1,x2,x1x2,x2^2,x1x2^2"
    specification: {lower: 100}
    desirability: {goal: maximize, lower: 60, upper: 160}
