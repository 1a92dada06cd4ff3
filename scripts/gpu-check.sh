#!/usr/bin/env bash
# The GPU check of the `cuda` build, in two halves.
#
#   bash scripts/gpu-check.sh prepare   here, on the CPU machine: builds what the GPU machine needs
#                                       into .gpu-check/ (git-ignored, under 64 MiB): the stripped
#                                       cuda binary (compressed), a store holding the ci profile's
#                                       and the default profile's Cylinders datasets, and the
#                                       PyTorch reference step.
#   bash scripts/gpu-check.sh run       there (no Rust, no network), with .gpu-check/ carried: writes
#                                       everything to $OUT (default gpu-check-out/): logs, the
#                                       benchmarks, the comparison of cuda:0 against the CPU.
#
# What `run` measures, in this order (each step bounded in time, so a slow one cannot starve the rest):
#   1. `pipeline bench train` for lstm3 at P = 256 and 1024 on cuda:0 and on the CPU: ms per step,
#      and the first step's loss from the same seeded weights and batch on both devices;
#   2. PyTorch's same training step on the same GPU;
#   3. the ci profile's train/cylinders-lstm3 (3 seeds) and its evaluation on cuda:0 and on the CPU:
#      final validation losses and the evaluation summaries side by side (compare.md);
#   4. one training at the `paper` profile's scale for 2 000 steps on cuda:0, timed.
set -uo pipefail
cd "$(dirname "$0")/.."
carry=.gpu-check

prepare() {
  set -e
  bash scripts/build-cuda.sh
  mkdir -p "$carry"
  strip -o "$carry/pipeline" target/cuda/release/pipeline
  gzip -9 -f "$carry/pipeline"
  # The datasets the trainings read, built here once by the CPU binary (a dataset's bytes are the
  # same whichever build made it, so the GPU machine finds them in the store and builds no dataset).
  local cpu_bin="${CARGO_TARGET_DIR:-$HOME/.cache/pipeline/target}/release/pipeline"
  [ -x "$cpu_bin" ] || cargo build --release --locked
  rm -rf "$carry/store"
  "$cpu_bin" --artifacts "$carry/store" run simulate/cylinders --profile ci --reports "$carry/unused-reports"
  "$cpu_bin" --artifacts "$carry/store" run simulate/cylinders --profile default --reports "$carry/unused-reports"
  rm -rf "$carry/unused-reports"
  cp ../shared/bench/torch_train_step.py "$carry/"
  grep -qxF "/$carry/" .git/info/exclude 2>/dev/null || echo "/$carry/" >> .git/info/exclude
  du -sh "$carry" "$carry"/*
}

# Puts the CUDA libraries the binary links (cuBLAS, cuRAND, NVRTC, the runtime) on the loader's
# path: they come with the GPU machine's PyTorch wheels; libcuda comes with its driver.
find_libraries() {
  local dirs=""
  for so in libcublas.so.13 libcublasLt.so.13 libcurand.so.10 libnvrtc.so.13 libcudart.so.13; do
    local hit
    hit=$(find / -xdev -name "$so" -not -path '*/proc/*' 2>/dev/null | head -n 1)
    [ -n "$hit" ] && dirs="$dirs:$(dirname "$hit")"
  done
  export LD_LIBRARY_PATH="${dirs#:}${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

run() {
  local out="${OUT:-gpu-check-out}"
  mkdir -p "$out"
  exec > >(tee "$out/gpu-check.log") 2>&1
  local bin=/tmp/pipeline-cuda store=/tmp/gpu-check-store
  gunzip -c "$carry/pipeline.gz" > "$bin" && chmod +x "$bin"
  find_libraries
  echo "LD_LIBRARY_PATH=$LD_LIBRARY_PATH"
  ldd "$bin" | grep -E 'cuda|cublas|curand|nvrtc|not found'
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$out/gpu.txt"
  rm -rf "$store" && cp -r "$carry/store" "$store"
  local P="$bin --artifacts $store"

  echo "== 1. training step: cuda:0 and the CPU"
  for dev in cuda:0 cpu; do
    for points in 256 1024; do
      timeout 240 $P bench train --variant lstm3 --points "$points" --threads 1 --device "$dev" | tee "$out/bench-$dev-$points.txt"
    done
  done

  echo "== 2. PyTorch's step on the same GPU"
  PYTHONUNBUFFERED=1 timeout 180 python3 "$carry/torch_train_step.py" --device cuda --variants lstm3 --points 256,1024 --threads 1 --json "$out/torch.json" | tee "$out/torch.txt"

  echo "== 3. the ci training and evaluation on cuda:0 and on the CPU"
  for dev in cuda:0 cpu; do
    local t0=$SECONDS
    timeout 300 $P run evaluate/cylinders-lstm3 --profile ci --device "$dev" --reports "/tmp/reports-$dev" --jobs 3 || echo "ci run on $dev failed: $?"
    echo "ci train + evaluate on $dev: $(( SECONDS - t0 )) s"
    for stage in train/cylinders-lstm3 train/cylinders-lstm3@1 train/cylinders-lstm3@2 evaluate/cylinders-lstm3 evaluate/cylinders-lstm3@1 evaluate/cylinders-lstm3@2; do
      local dir
      dir=$($P path "$stage" --profile ci --device "$dev" 2>/dev/null) || continue
      local name="${dev%%:*}-${stage//\//_}"
      name="${name//@/_}"
      [ -f "$dir/model.json" ] && cp "$dir/model.json" "$out/$name.model.json"
      [ -f "$dir/summary.json" ] && cp "$dir/summary.json" "$out/$name.summary.json"
    done
  done
  python3 - "$out" <<'EOF' | tee "$out/compare.md"
import glob, json, os, statistics, sys
out = sys.argv[1]
def load(dev, kind):
    return [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, f"{dev}-{kind}*")))]
for dev in ("cuda", "cpu"):
    vals = [m.get("final_val_loss") for m in load(dev, "train_cylinders-lstm3")]
    print(f"{dev}: final validation losses {vals}")
cu, cp = load("cuda", "train_cylinders-lstm3"), load("cpu", "train_cylinders-lstm3")
for a, b in zip(cu, cp):
    print(f"seed: cuda {a['final_val_loss']:.6g}, cpu {b['final_val_loss']:.6g}, relative {abs(a['final_val_loss'] - b['final_val_loss']) / abs(b['final_val_loss']):.3%}")
cs, ps = load("cuda", "evaluate_cylinders-lstm3"), load("cpu", "evaluate_cylinders-lstm3")
if cs and ps:
    print("\n| metric | cuda mean | cpu mean | cpu sd | |cuda − cpu| / cpu sd |\n|---|---:|---:|---:|---:|")
    for k in sorted(ps[0]):
        if not all(isinstance(p.get(k), (int, float)) for p in ps + cs):
            continue
        c = statistics.mean(x[k] for x in cs); p = statistics.mean(x[k] for x in ps)
        sd = statistics.stdev(x[k] for x in ps) if len(ps) > 1 else float("nan")
        print(f"| {k} | {c:.6g} | {p:.6g} | {sd:.3g} | {abs(c - p) / sd if sd else float('nan'):.2f} |")
EOF

  echo "== 4. one training at the paper profile's scale, 2 000 steps, on cuda:0"
  local t0=$SECONDS
  timeout 420 $P run train/cylinders-lstm3 --profile paper --set train.steps=2000 --set train.val_every=500 --device cuda:0 --reports /tmp/reports-paper
  echo "paper-scale training, 2000 steps on cuda:0: $(( SECONDS - t0 )) s (exit $?)"
  local dir
  dir=$($P path train/cylinders-lstm3 --profile paper --set train.steps=2000 --set train.val_every=500 --device cuda:0 2>/dev/null) && cp "$dir/model.json" "$out/paper-2000.model.json"
}

case "${1:-}" in
  prepare) prepare ;;
  run) run ;;
  *) echo "usage: bash scripts/gpu-check.sh prepare | run" >&2; exit 2 ;;
esac
