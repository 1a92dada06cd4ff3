#!/usr/bin/env bash
# Builds target/cuda/release/pipeline: the pipeline with candle's CUDA backend (`--features cuda`,
# `--device cuda:0`), for a Hopper GPU (compute capability 9.0), on a machine with no GPU and no
# CUDA installed. The CPU build in the default target folder is left untouched.
#
# The CUDA 13.0 compiler and libraries come from NVIDIA's pinned PyPI wheels, installed under
# .cuda/ (git-ignored). 13.0 because the GPU machines run driver 580 (CUDA 13.0): PTX from a newer
# compiler may not load there. The driver library itself (libcuda) is not a wheel: the binary is
# linked against a stub with its name and symbols, and finds the real one on the GPU machine.
#
# Usage: bash scripts/build-cuda.sh            (then: target/cuda/release/pipeline --help)
# Environment: CUDA_COMPUTE_CAP (default 90), CARGO_BUILD_JOBS as for any cargo build.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

root="$PWD/.cuda"
wheels="$root/wheels"
cuda="$wheels/nvidia/cu13"
stub="$root/stub"

# 1. The toolkit: nvcc (+ nvvm's cicc and the crt headers it needs), the runtime and CCCL headers,
#    and the libraries candle links dynamically (cuBLAS, cuRAND, NVRTC).
if [ ! -x "$cuda/bin/nvcc" ] || [ ! -f "$cuda/lib/libcublas.so.13" ]; then
  echo "installing the CUDA 13.0 wheels into $wheels"
  python3 -m pip install --quiet --disable-pip-version-check --no-deps --only-binary=:all: --target "$wheels" --upgrade \
    nvidia-cuda-nvcc==13.0.88 nvidia-nvvm==13.0.88 nvidia-cuda-crt==13.0.88 \
    nvidia-cuda-runtime==13.0.96 nvidia-cuda-cccl==13.0.85 \
    nvidia-cuda-nvrtc==13.0.88 nvidia-curand==10.4.0.35 nvidia-cublas==13.0.2.14
fi
"$cuda/bin/nvcc" --version | tail -n 2

# 2. What the linker looks for: unversioned names of the wheels' libraries, and libcuda.
(
  cd "$cuda/lib"
  for lib in libcudart.so.13 libcublas.so.13 libcublasLt.so.13 libnvrtc.so.13 libcurand.so.10; do
    ln -sf "$lib" "${lib%.so.*}.so"
  done
)
cargo fetch --locked --quiet
cudarc_version=$(awk '/^name = "cudarc"$/ { getline; gsub(/"/, "", $3); print $3 }' Cargo.lock)
driver_sys=$(ls -d "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/cudarc-"$cudarc_version"/src/driver/sys/mod.rs | head -n 1)
mkdir -p "$stub"
if [ ! -f "$stub/libcuda.so" ] || [ "$driver_sys" -nt "$stub/libcuda.so" ]; then
  # Every driver function cudarc can call, as a symbol that fails if it were ever run here; the
  # soname is the driver's, so the GPU machine's real libcuda.so.1 is the one loaded there.
  grep -oE '^pub unsafe fn cu[A-Za-z0-9_]+' "$driver_sys" | awk '{ print "int " $4 "(void) { return 999; }" }' | sort -u > "$stub/libcuda_stub.c"
  cc -shared -fPIC -Wl,-soname,libcuda.so.1 -o "$stub/libcuda.so" "$stub/libcuda_stub.c"
fi
# The name the binary asks the loader for, so that it also starts here (and says, on
# `--device cuda:0`, that no device answers) with LD_LIBRARY_PATH="$stub:$cuda/lib".
ln -sf libcuda.so "$stub/libcuda.so.1"

# 3. The build: candle's kernels compiled by the wheels' nvcc for the chosen compute capability.
export PATH="$cuda/bin:$PATH"
export CUDA_HOME="$cuda" CUDA_PATH="$cuda" CUDA_ROOT="$cuda"
export CUDA_COMPUTE_CAP="${CUDA_COMPUTE_CAP:-90}"
export CUDARC_CUDA_VERSION=13000
export NVCC_CCBIN="${NVCC_CCBIN:-$(command -v g++ || command -v c++)}"
export LIBRARY_PATH="$cuda/lib:$stub${LIBRARY_PATH:+:$LIBRARY_PATH}"
export RUSTFLAGS="${RUSTFLAGS:-} -L native=$cuda/lib -L native=$stub"
cargo build --release --locked --features cuda --target-dir target/cuda --bin pipeline

bin=target/cuda/release/pipeline
echo "built $bin ($(du -h "$bin" | cut -f1)) in $(( $(date +%s) - start )) s"
