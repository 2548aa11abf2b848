# Montgomery, "Design and Analysis of Experiments", Example 7.2: the filtration-rate 2^4
# (Example 6.2) run in two blocks with ABCD confounded; block 1 is 20 units lower.
data: filtration_two_blocks.csv
factors:
  - {column: temperature, low: -1, high: 1}
  - {column: pressure, low: -1, high: 1}
  - {column: concentration, low: -1, high: 1}
  - {column: stir_rate, low: -1, high: 1}
blocks: {column: block}
responses:
  - column: filtration_rate
    model: "x1,x3,x4,x1x3,x1x4"
