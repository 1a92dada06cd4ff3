#!/usr/bin/env bash
# The GPU check of the `cuda` build, in two halves.
#
#   bash scripts/gpu-check.sh prepare   here, on the CPU machine: builds what the GPU machine needs
#                                       into .gpu-check/ (git-ignored, well under 64 MiB): the
#                                       stripped cuda binary (compressed) and the PyTorch reference
#                                       step. (No store: a cuda build keys every stage apart from a
#                                       CPU build's, so the GPU machine builds its own datasets, in
#                                       seconds on its cores.)
#   bash scripts/gpu-check.sh run       there (no Rust, no network), with .gpu-check/ carried: writes
#                                       three files to $OUT (default gpu-check-out/): the log, the
#                                       comparison of cuda:0 against the CPU (compare.md), and every
#                                       output in one archive (gpu-check.tar.gz), renewed after each
#                                       step so that a run cut short still returns what it did.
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
  rm -rf "$carry/store"
  cp ../shared/bench/torch_train_step.py "$carry/"
  grep -qxF "/$carry/" .git/info/exclude 2>/dev/null || echo "/$carry/" >> .git/info/exclude
  du -sh "$carry" "$carry"/*
}

# Puts the CUDA libraries the binary links (cuBLAS, cuRAND, NVRTC, the runtime) on the loader's
# path: they come with the GPU machine's PyTorch wheels; libcuda comes with its driver.
find_libraries() {
  local roots dirs="" so hit dir
  # Python's packages first (PyTorch's CUDA wheels), then the usual places, then everywhere.
  roots="$(python3 -c 'import site; print(" ".join(site.getsitepackages()))' 2>/dev/null) /usr/local/cuda /usr/lib /opt"
  for so in libcublas.so.13 libcublasLt.so.13 libcurand.so.10 libnvrtc.so.13 libcudart.so.13; do
    # shellcheck disable=SC2086
    hit=$(find $roots -name "$so" 2>/dev/null | head -n 1)
    [ -n "$hit" ] || hit=$(find / -xdev -name "$so" 2>/dev/null | head -n 1)
    [ -n "$hit" ] || { echo "warning: $so not found" >&2; continue; }
    dir=$(dirname "$hit")
    case ":$dirs:" in *":$dir:"*) ;; *) dirs="$dirs:$dir" ;; esac
  done
  export LD_LIBRARY_PATH="${dirs#:}${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

run() {
  local dest="${OUT:-gpu-check-out}"
  mkdir -p "$dest"
  # Everything is written under $out and packed into one archive after each step: what comes back
  # from the GPU machine is a few files with plain names.
  out=/tmp/gpu-check-out
  rm -rf "$out" && mkdir -p "$out"
  exec > >(tee "$dest/gpu-check.log") 2>&1
  pack() { tar czf "$dest/gpu-check.tar.gz" -C "$(dirname "$out")" "$(basename "$out")"; [ -f "$out/compare.md" ] && cp "$out/compare.md" "$dest/"; return 0; }
  local bin=/tmp/pipeline-cuda store=/tmp/gpu-check-store
  gunzip -c "$carry/pipeline.gz" > "$bin" && chmod +x "$bin"
  find_libraries
  echo "LD_LIBRARY_PATH=$LD_LIBRARY_PATH"
  ldd "$bin" | grep -E 'cuda|cublas|curand|nvrtc|not found'
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$out/gpu.txt"
  rm -rf "$store"
  local P="$bin --artifacts $store"

  echo "== 1. training step: cuda:0 and the CPU"
  for dev in cuda:0 cpu; do
    for points in 256 1024; do
      timeout 240 $P bench train --variant lstm3 --points "$points" --threads 1 --device "$dev" | tee "$out/bench-${dev%%:*}-$points.txt"
    done
  done
  pack

  echo "== 2. PyTorch's step on the same GPU"
  PYTHONUNBUFFERED=1 timeout 180 python3 "$carry/torch_train_step.py" --device cuda --variants lstm3 --points 256,1024 --threads 1 --json "$out/torch.json" | tee "$out/torch.txt"
  pack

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

  pack
  echo "== 4. one training at the paper profile's scale, 2 000 steps, on cuda:0"
  local t0=$SECONDS
  timeout 420 $P run train/cylinders-lstm3 --profile paper --set train.steps=2000 --set train.val_every=500 --set train/cylinders-lstm3.seeds=1 --device cuda:0 --reports /tmp/reports-paper
  echo "paper-scale training, 2000 steps on cuda:0: $(( SECONDS - t0 )) s (exit $?)"
  local dir
  dir=$($P path train/cylinders-lstm3 --profile paper --set train.steps=2000 --set train.val_every=500 --set train/cylinders-lstm3.seeds=1 --device cuda:0 2>/dev/null) && cp "$dir/model.json" "$out/paper-2000.model.json"
  pack
}

case "${1:-}" in
  prepare) prepare ;;
  run) run ;;
  *) echo "usage: bash scripts/gpu-check.sh prepare | run" >&2; exit 2 ;;
esac
