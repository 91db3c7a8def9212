# beast-export: run expert missions, record every step and write a LeRobot dataset (codebase v3.0).
#   beast-export out_dir=/tmp/lerobot episodes=24                one process
#   beast-export out_dir=/tmp/lerobot episodes=240 use_videos=true camera_size=128
#   beast-export -m out_dir=/tmp/lerobot episodes=240 num_shards=4 shard=0,1,2,3 hydra/launcher=joblib
#   beast-export mode=merge out_dir=/tmp/lerobot episodes=240 num_shards=4     after the shards
#   beast-export out_dir=/tmp/lerobot episodes=24 resume=true    continue an interrupted export
defaults:
  - export_schema
  - paths: default
  - hydra: default
  - _self_

mode: record
out_dir: ${paths.artifacts}/lerobot/kitchen-missions
parts_dir: ${out_dir}.parts
repo_id: beast-exp/kitchen-missions
episodes: 24
seed_start: 0
seed_stride: 4
mission_types: []
shard: 0
num_shards: 1
chunk_episodes: 8
resume: false
overwrite: false
keep_parts: false
fidelity: fast
camera: beast_head
camera_size: 128
use_videos: false
vcodec: h264
fps: 5
base_step_seconds: 1.0
progress: true
