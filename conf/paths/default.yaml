# Every output location is decided here (and in hydra/default.yaml), never in code.
# outputs are relative to the working directory (or BEAST_ROOT); shipped config files live
# beside the code (conf/), wherever the command is run from
root: ${oc.env:BEAST_ROOT,.}
conf: ${beast_conf_dir:}
artifacts: ${oc.env:BEAST_ARTIFACTS,${paths.root}/artifacts}
data: ${paths.artifacts}/data
reports: ${paths.artifacts}/reports
runtime: ${paths.artifacts}/runtime
