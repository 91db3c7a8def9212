# BEAST paper, Table 4 (percent): offline mission success, overall.
beast: 22.37
arena_vl_baseline: 34.20
# per mission type (the paper's names): BEAST, and the Arena VL baseline with QA
by_type:
  "pickup&deliver": {beast: 8.42, vl_qa: 27.36}
  insertInDevice: {beast: 29.38, vl_qa: 20.90}
  toggleDevice: {beast: 66.67, vl_qa: 81.90}
  "heat&deliver": {beast: 5.13, vl_qa: 28.20}
  "freeze&deliver": {beast: 8.33, vl_qa: 8.33}
  "repair&deliver": {beast: 12.96, vl_qa: 29.62}
  "color&deliver": {beast: 0.00, vl_qa: 0.00}
  "fill&deliver": {beast: 4.17, vl_qa: 22.91}
  "clean&deliver": {beast: 0.00, vl_qa: 19.10}
  pourContainer: {beast: 34.19, vl_qa: 30.76}
