# beast-report: run the evaluation stages at a scale and write one report of every table of
# both papers (BEAST Tables 1-4 and 6, RoboEXP's exploration suites, performance), with a
# regression gate against committed reference metrics.
#   beast-report                                   default scale (the make-demo scale; hours on 2 cores)
#   beast-report report_scale=ci gate=true         CI scale, fail on a regression (.ci/run)
#   beast-report report_scale=ci update_reference=true   rewrite eval/reference/ci.json
#   beast-report report_scale=ci update_reference=true reference_from=DIR   ... from a finished report
#   beast-report stages=[qualitative,performance] inputs.bundle_dir=artifacts/runtime \
#       inputs.data_dir=artifacts/data 'inputs.eval_dir=artifacts/reports/predictor/*'   from a finished make demo
# Writes out/report.md, report.html (images inline), metrics.json and PNG figures; the stages'
# own outputs (data, checkpoints, stage reports, logs) go to work_dir.
defaults:
  - report_schema
  - paths: default
  - report_scale: default
  - hydra: default
  - _self_

stamp: ${now:%Y-%m-%d_%H-%M-%S}
out: ${paths.reports}/${stamp}
work_dir: ${paths.artifacts}/report_stages/${stamp}
# which stages to run; a section whose stage is not run (and whose output is not given under
# inputs) says which command makes it
stages: [predictor, qualitative, vision, missions, exploration, performance]
# outputs of stages that already ran: a set path is used as is and that step is not run;
# a glob (quoted, e.g. 'artifacts/reports/predictor/*') takes the newest match
inputs:
  data_dir: ""               # beast-augment out_dir
  bundle_dir: ""             # runtime bundle (beast-train runtime_dir), e.g. artifacts/runtime
  eval_dir: ""               # beast-eval out (metrics.json, splits.png, action_confusion.png)
  vision_data_dir: ""        # beast-render-vision out_dir
  vision_checkpoint_dir: ""  # beast-train-vision out_dir (its runtime copy works as well)
  vision_eval_maskrcnn: ""   # beast-eval-vision backend=maskrcnn out
  vision_eval_oracle: ""     # beast-eval-vision backend=oracle out
  missions_oracle: ""        # beast missions --backend oracle --out DIR
  missions_maskrcnn: ""      # beast missions --backend maskrcnn --out DIR
  exploration_json: ""       # python benchmarks/bench_explore.py --json F
  acsg_png: ""               # beast explore --out DIR: DIR/acsg.png
  performance_json: ""       # a performance.json an earlier beast-report wrote
gate: false                  # compare with the reference; exit 1 with a table of what regressed
update_reference: false      # rewrite the reference file from this run (an explicit, visible change)
reference_from: ""           # with update_reference: adopt a finished report (DIR/metrics.json) instead of a new run
reference_file: ${paths.conf}/../eval/reference/${scale.name}.json
tolerances: ${paths.conf}/report/tolerances.yaml
qualitative: ${paths.conf}/report/instructions.yaml
paper_table4: ${paths.conf}/reference/paper_table4.yaml
explore_config: ${paths.conf}/explore/default.yaml
print_summary: true          # print the summary tables to stdout at the end
