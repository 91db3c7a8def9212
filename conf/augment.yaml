# beast-augment: generate the template-augmented instruction datasets.
#   beast-augment seed=3 out_dir=/tmp/data            one run
#   beast-augment experiment=small                    a small, fast configuration
#   beast-augment -m seed=1,2 'out_dir=/tmp/data_${seed}'   a multirun sweep
defaults:
  - augment_schema
  - paths: default
  - data: augmented
  - hydra: default
  - _self_
  - experiment: null

seed: 0
out_dir: ${paths.data}
ontology_dir: ${paths.conf}/ontology
templates: ${paths.conf}/grammar/templates.yaml
progress: true
