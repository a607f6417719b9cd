#!/usr/bin/env bash
# The GPU check for a machine with a GPU (no internet needed): builds sacpid with the GPU
# backends that can be built here, then times the SAC update on the GPU and on the CPU side
# by side at paper size (2x512, batch 512) and the fast config, and runs a short seeded
# training on the GPU. Prints one table and the GPU's name.
#
#   scripts/gpu-check.sh                 # cuda where it builds, else wgpu
#   scripts/gpu-check.sh --device wgpu   # wgpu only (Vulkan; also Mesa's software device)
#
# wgpu needs a Vulkan loader and an ICD for the GPU: the script checks `vulkaninfo --summary`
# (vulkan-tools) or, without it, for libvulkan.so.1 and an ICD file under
# /usr/share/vulkan/icd.d or /etc/vulkan/icd.d. cuda needs the CUDA toolkit (nvcc, libcuda)
# and burn's LLVM bundle, which its build script downloads once (see docs/gpu.md to prepare
# an offline machine); where neither is present the cuda build is skipped with the reason.
# The checks after the build took 7 min on Mesa's software device here (2-core VM); on a GPU
# the update rows take far less (not yet measured: no GPU has been lent).
set -euo pipefail
cd "$(dirname "$0")/.."

want=""
while [ $# -gt 0 ]; do
    case "$1" in
        --device) want="$2"; shift 2 ;;
        --device=*) want="${1#--device=}"; shift ;;
        -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
        *) echo "gpu-check: unknown option $1" >&2; exit 2 ;;
    esac
done
case "$want" in ""|wgpu|cuda) ;; *) echo "gpu-check: --device is wgpu or cuda" >&2; exit 2 ;; esac

# The Vulkan WSI layers of Mesa probe for a Wayland or X display; a headless machine has
# neither, and without XDG_RUNTIME_DIR libwayland prints an error per probe.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"

gpu_name="none found"
if command -v nvidia-smi >/dev/null 2>&1; then
    gpu_name="$(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | head -1)"
fi

# (Outputs captured first: under pipefail, `grep -q` closing a pipe early would read as failure.)
vulkan_ok() {
    if command -v vulkaninfo >/dev/null 2>&1; then
        grep -q deviceName <<<"$(vulkaninfo --summary 2>/dev/null || true)"
    else
        grep -q libvulkan.so.1 <<<"$(ldconfig -p 2>/dev/null || true)" &&
            ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json >/dev/null 2>&1
    fi
}

cuda_ok() {
    command -v nvcc >/dev/null 2>&1 || [ -e /usr/local/cuda/bin/nvcc ] || return 1
    grep -q libcuda.so <<<"$(ldconfig -p 2>/dev/null || true)"
}

# Build with these features and copy the binary cargo reports to target/release/sacpid-NAME
# (the path from cargo itself: target/release/sacpid is shared by every feature set).
build_as() {
    local name=$1 features=$2 exe
    exe="$(cargo build --release --features "$features" --message-format=json 2>/dev/null |
        python3 -c 'import json,sys
exe=[m["executable"] for m in map(json.loads, sys.stdin) if m.get("reason")=="compiler-artifact" and m.get("executable") and m["target"]["name"]=="sacpid"]
print(exe[-1] if exe else "")')"
    [ -n "$exe" ] || return 1
    cp "$exe" "target/release/sacpid-$name"
}

devices=()
if [ "$want" = "" ] || [ "$want" = "cuda" ]; then
    if cuda_ok; then
        echo "gpu-check: building --features cuda (burn's build script fetches its LLVM bundle once)" >&2
        if build_as cuda cuda; then
            devices+=(cuda)
        else
            echo "gpu-check: the cuda build failed (offline without the LLVM bundle? docs/gpu.md)" >&2
        fi
    else
        echo "gpu-check: no CUDA toolkit (nvcc, libcuda): cuda skipped" >&2
    fi
fi
if [ "$want" = "wgpu" ] || { [ "$want" = "" ] && [ ${#devices[@]} -eq 0 ]; }; then
    if vulkan_ok; then
        echo "gpu-check: building --features wgpu" >&2
        build_as wgpu wgpu || { echo "gpu-check: the wgpu build failed" >&2; exit 1; }
        devices+=(wgpu)
    else
        echo "gpu-check: no Vulkan device (vulkaninfo --summary finds none): wgpu skipped" >&2
    fi
fi
if [ ${#devices[@]} -eq 0 ]; then
    echo "gpu-check: no GPU backend could be built and opened here" >&2
    exit 1
fi

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
for d in "${devices[@]}"; do
    bin="target/release/sacpid-$d"
    # CPU and GPU interleaved, twice: the machine's load changes between runs.
    for round in 1 2; do
        "$bin" bench train --device cpu --json > "$out/cpu-$round.json"
        "$bin" bench train --device "$d" --json > "$out/$d-$round.json"
    done
    "$bin" train --path path1 --config configs/fast.toml --episodes 6 --seed 1 \
        --device "$d" --out "$out/train-$d" --models-dir "$out/models" > "$out/train-$d.json" \
        2> "$out/train-$d.log" || { tail -5 "$out/train-$d.log" >&2; exit 1; }
done
elapsed=$(( $(date +%s) - start ))

python3 - "$out" "$gpu_name" "$elapsed" "${devices[@]}" <<'EOF'
import json, statistics, sys
out, gpu, elapsed, devices = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
def rows(name):
    runs = [json.load(open(f"{out}/{name}-{r}.json")) for r in (1, 2)]
    return runs[0]["backend"], {row["label"]: statistics.median([x["rows"][i]["update_ms"] for x in runs])
            for i, row in enumerate(runs[0]["rows"])}
cpu_backend, cpu = rows("cpu")
print(f"GPU: {gpu}")
print(f"CPU: {json.load(open(f'{out}/cpu-1.json'))['cpu']}")
for d in devices:
    backend, gpu_rows = rows(d)
    print(f"\nSAC update, median ms of 2 interleaved runs ({cpu_backend} vs {backend})")
    print(f"{'network / batch':<30} {'cpu ms':>9} {d + ' ms':>9} {'speed-up':>9}")
    for label, c in cpu.items():
        g = gpu_rows[label]
        print(f"{label:<30} {c:>9.2f} {g:>9.2f} {c / g:>8.2f}x")
    s = json.load(open(f"{out}/train-{d}/summary.json"))
    print(f"\ntrain --device {d}, path1, fast config, 6 episodes, seed 1: {s['updates']} updates in "
          f"{s['wall_s']:.0f} s, final eval success {100 * s['final_eval_success']:.0f}% ({s['device']})")
print(f"\nchecks after the build: {elapsed} s")
EOF
