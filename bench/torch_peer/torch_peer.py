#!/usr/bin/env python3
"""The PyTorch peer of mixsup's centerpoint-pillar network (issue 6).

Rebuilds the network with torch.nn.functional from mixsup's frozen weights file (parsed here,
format: io/weights/README.md), feeds it the network inputs that torch_peer_io dumped from
mixsup (point features, pillar of each point, pillar coordinates on the BEV canvas), checks
that both outputs match mixsup's, then times torch on one thread and mixsup's network (via
torch_peer_io --time-runs) in interleaved rounds and prints the ratio.

Only the network is compared: pillarisation and decoding would be Python loops or a different
algorithm on the torch side, which would measure Python rather than the network.
"""

import argparse
import json
import os
import re
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import warnings
import zlib

# One thread everywhere before torch starts its pools.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_var] = "1"

try:
    import numpy as np
    import torch
    import torch.nn.functional as F
except ImportError as _e:
    # Debian's python3-torch lives in the system interpreter; a pyenv or venv python3 first on
    # PATH does not see it, so retry once with Debian's.
    _system = "/usr/bin/python3"
    if os.path.realpath(sys.executable) != os.path.realpath(_system) and os.access(
            _system, os.X_OK) and "TORCH_PEER_REEXEC" not in os.environ:
        os.environ["TORCH_PEER_REEXEC"] = "1"
        os.execv(_system, [_system] + sys.argv)
    sys.exit(f"torch_peer: {_e}: install python3-torch and python3-numpy "
             "(toolchain/install-deps --bench-peer)")

# index_reduce_ is marked beta in torch 1.13; its result is checked against mixsup below.
warnings.filterwarnings("ignore", message=".*index_reduce.*beta.*")

ARCHITECTURE = "centerpoint-pillar"
MAGIC = b"MIXSUPW\0"
PREAMBLE = struct.Struct("<8sIIQQIIQQQ")
TABLE_ENTRY = struct.Struct("<IIIIQQ")
DTYPE_FLOAT32 = 1


class PeerError(Exception):
    pass


def pad8(n):
    return (n + 7) // 8 * 8


def read_weights(path):
    """Returns (architecture, config dict, {name: float32 ndarray}) of a mixsup weights file."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < PREAMBLE.size or data[:8] != MAGIC:
        raise PeerError(f"{path}: not a mixsup weights file (bad magic)")
    (_, version, count, header_bytes, payload_bytes, arch_bytes, _, config_bytes, _table_bytes,
     _) = PREAMBLE.unpack_from(data, 0)
    if version != 1:
        raise PeerError(f"{path}: wrong format version {version}")
    end = header_bytes + payload_bytes
    if len(data) != end + 4:
        raise PeerError(f"{path}: size {len(data)}, header says {end + 4}")
    stored = struct.unpack_from("<I", data, end)[0]
    computed = zlib.crc32(data[:end]) & 0xFFFFFFFF
    if stored != computed:
        raise PeerError(f"{path}: corrupt: checksum mismatch (stored {stored:#x}, computed "
                        f"{computed:#x})")
    o = PREAMBLE.size
    arch = data[o:o + arch_bytes].decode("utf-8")
    o += pad8(arch_bytes)
    config = json.loads(data[o:o + config_bytes].decode("utf-8"))
    o += pad8(config_bytes)
    tensors = {}
    for _ in range(count):
        name_bytes, dtype, rank, _, offset, nbytes = TABLE_ENTRY.unpack_from(data, o)
        o += TABLE_ENTRY.size
        shape = struct.unpack_from(f"<{rank}Q", data, o)
        o += 8 * rank
        name = data[o:o + name_bytes].decode("utf-8")
        o += pad8(name_bytes)
        if dtype != DTYPE_FLOAT32:
            raise PeerError(f"{path}: tensor '{name}': unknown dtype {dtype}")
        start = header_bytes + offset
        values = np.frombuffer(data, dtype="<f4", count=nbytes // 4, offset=start)
        tensors[name] = values.reshape(shape).astype(np.float32)
    return arch, config, tensors


class PeerNetwork:
    """models/detectors/src/architecture.cpp's graph, frozen form (batch norm already folded into
    every weight and bias; ReLU after every layer but the two output convolutions)."""

    def __init__(self, config, tensors, channels_last):
        b = config["backbone"]
        g = config["grid"]
        self.width = int(round((g["x_max"] - g["x_min"]) / g["pillar"]))
        self.height = int(round((g["y_max"] - g["y_min"]) / g["pillar"]))
        self.channels_last = channels_last
        self.pfn_channels = b["pfn_channels"]
        fmt = torch.channels_last if channels_last else torch.contiguous_format

        def t(name):
            if name not in tensors:
                raise PeerError(f"missing tensor '{name}'")
            return torch.from_numpy(tensors[name])

        def conv(name):
            # HWIO -> OIHW
            return (t(name + ".weight").permute(3, 2, 0, 1).contiguous(memory_format=fmt),
                    t(name + ".bias").contiguous())

        def deconv(name):
            # [in][k][k][out] -> torch's [in][out][k][k]
            return (t(name + ".weight").permute(0, 3, 1, 2).contiguous(memory_format=fmt),
                    t(name + ".bias").contiguous())

        self.pfn_w = t("pfn.weight").contiguous()  # [in][out]: x @ W
        self.pfn_b = t("pfn.bias").contiguous()
        self.blocks = []
        self.ups = []
        for i in range(3):
            # 3x3 convolutions, padding kernel // 2 = 1 (models/nn/src/graph.cpp).
            layers = [(conv(f"block{i}.0"), 2)]
            layers += [(conv(f"block{i}.{j}"), 1) for j in range(1, b["convs"][i] + 1)]
            self.blocks.append(layers)
            self.ups.append(("conv", conv(f"up{i}"), 1) if i == 0 else
                            ("deconv", deconv(f"up{i}"), 1 << i))
        self.shared = conv("head.shared")
        self.heatmap = conv("head.heatmap")
        self.regression = conv("head.regression")

    def forward(self, points, pillar_of_point, cell_of_pillar, pillars, mark=None):
        # mark(stage), when given, is called after each stage (--breakdown); torch runs eagerly
        # on the CPU, so the time between two calls is that stage's.
        # Linear + folded BN + ReLU on every kept point.
        x = torch.addmm(self.pfn_b, points, self.pfn_w).relu_()
        if mark:
            mark("pfn (linear)")
        # Max per pillar. After the ReLU every value is >= 0, so a zero-initialised max gives
        # mixsup's "0 for an empty pillar" exactly. index_reduce_ is the fastest of torch's
        # segment maxima here (scatter_reduce_ took 1.6x as long on this host).
        c = self.pfn_channels
        pooled = torch.zeros(pillars, c).index_reduce_(0, pillar_of_point, x, "amax",
                                                       include_self=True)
        if mark:
            mark("pillar max")
        # Scatter to the BEV canvas: rows of an NHWC canvas; the NCHW view of it is channels_last.
        canvas = torch.zeros(self.height * self.width, c)
        canvas.index_copy_(0, cell_of_pillar, pooled)
        x = canvas.view(1, self.height, self.width, c).permute(0, 3, 1, 2)
        if not self.channels_last:
            x = x.contiguous()
        if mark:
            mark("scatter to BEV")
        ups = []
        for i, (layers, (kind, (w, bias), stride)) in enumerate(zip(self.blocks, self.ups)):
            for (lw, lb), s in layers:
                x = F.conv2d(x, lw, lb, stride=s, padding=1).relu_()
            if mark:
                mark(f"block{i}")
            if kind == "conv":
                ups.append(F.conv2d(x, w, bias).relu_())
            else:
                ups.append(F.conv_transpose2d(x, w, bias, stride=stride).relu_())
            if mark:
                mark(f"up{i}")
        x = torch.cat(ups, dim=1)
        if mark:
            mark("concat")
        w, bias = self.shared
        x = F.conv2d(x, w, bias, padding=1).relu_()
        if mark:
            mark("head.shared")
        w, bias = self.heatmap
        heat = F.conv2d(x, w, bias, padding=1)
        w, bias = self.regression
        reg = F.conv2d(x, w, bias, padding=1)
        if mark:
            mark("head.heatmap + head.regression")
        return heat, reg


def load_raw(frame_dir, entry):
    dtype = {"float32": "<f4", "int32": "<i4"}[entry["dtype"]]
    a = np.fromfile(os.path.join(frame_dir, entry["file"]), dtype=dtype)
    shape = tuple(entry["shape"])
    if a.size != int(np.prod(shape)):
        raise PeerError(f"{entry['file']}: {a.size} values for shape {shape}")
    return a.reshape(shape)


def peer_inputs(frame_dir, frame, width):
    inp = frame["inputs"]
    points = torch.from_numpy(load_raw(frame_dir, inp["points"]).copy())
    pillar_of_point = torch.from_numpy(load_raw(frame_dir, inp["pillar_of_point"]).astype(np.int64))
    coords = load_raw(frame_dir, inp["coords"]).astype(np.int64)
    if coords.shape[0] and (coords[:, 0] != 0).any():
        raise PeerError("the peer handles batch 0 only")
    # torch's index ops take int64; converting mixsup's int32 indices once is the peer's
    # input format, not part of its network.
    cell_of_pillar = torch.from_numpy(coords[:, 1] * width + coords[:, 2])
    return points, pillar_of_point, cell_of_pillar, int(frame["pillars"])


def compare(name, mine, theirs):
    mine = mine.astype(np.float64)
    theirs = theirs.astype(np.float64)
    if mine.shape != theirs.shape:
        raise PeerError(f"{name}: torch shape {mine.shape}, mixsup {theirs.shape}")
    diff = np.abs(mine - theirs)
    max_abs = float(diff.max())
    max_rel = float((diff / np.maximum(np.abs(theirs), 1e-6)).max())
    # The relative figure is dominated by outputs near 0; one scaled by the output's range too.
    rel_range = max_abs / max(float(np.abs(theirs).max()), 1e-12)
    return max_abs, max_rel, rel_range


def loaded_blas():
    """The BLAS library torch's process mapped: Debian's alternatives pick reference BLAS or
    OpenBLAS, and the peer's speed depends on which (README.md)."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as f:
            libs = {line.split()[-1] for line in f if "blas" in line.split()[-1]}
    except OSError:
        return "unknown"
    real = sorted({os.path.realpath(p) for p in libs if p.startswith("/")})
    return ", ".join(real) if real else "none mapped"


def time_torch(net, inputs, runs):
    with torch.inference_mode():
        for _ in range(3):
            net.forward(*inputs)
        ms = []
        for _ in range(runs):
            t0 = time.perf_counter()
            net.forward(*inputs)
            ms.append((time.perf_counter() - t0) * 1e3)
    return ms


def torch_breakdown(net, inputs, runs):
    """Median ms per stage over `runs` forwards (after 3 warm-ups)."""
    stages = {}
    last = [0.0]

    def mark(name):
        now = time.perf_counter()
        stages.setdefault(name, []).append((now - last[0]) * 1e3)
        last[0] = now

    with torch.inference_mode():
        for i in range(3 + runs):
            last[0] = time.perf_counter()
            net.forward(*inputs, mark=mark if i >= 3 else None)
    return {k: statistics.median(v) for k, v in stages.items()}


MIXSUP_LINE = re.compile(r"^mixsup_network_ms median=([0-9.eE+-]+) min=([0-9.eE+-]+) runs=(\d+)",
                         re.M)


BREAKDOWN_LINE = re.compile(r"^mixsup_breakdown_json (.*)$", re.M)


def mixsup_breakdown(io_bin, weights, out_dir, seed, runs):
    """{stage: median ms} from torch_peer_io --breakdown (node by node, same kernels)."""
    r = subprocess.run([io_bin, "--weights", weights, "--out", out_dir, "--seed", str(seed),
                        "--time-runs", str(runs), "--breakdown"], capture_output=True, text=True,
                       check=False)
    m = BREAKDOWN_LINE.search(r.stdout) if r.returncode == 0 else None
    if not m:
        raise PeerError(f"torch_peer_io --breakdown failed ({r.returncode}): {r.stderr.strip()}")
    return {e["stage"]: e["median_ms"] for e in json.loads(m.group(1))["stages"]}


def time_mixsup(io_bin, weights, out_dir, seed, runs):
    r = subprocess.run([io_bin, "--weights", weights, "--out", out_dir, "--seed", str(seed),
                        "--time-runs", str(runs)], capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise PeerError(f"torch_peer_io failed ({r.returncode}): {r.stderr.strip()}")
    m = MIXSUP_LINE.search(r.stdout)
    if not m:
        raise PeerError(f"no mixsup_network_ms line in torch_peer_io's output:\n{r.stdout}")
    return float(m.group(1)), float(m.group(2))


def main():
    p = argparse.ArgumentParser(
        description="PyTorch peer of mixsup's detector network: same frozen weights, same inputs; "
                    "checks outputs, then times both on 1 thread, interleaved.")
    p.add_argument("--build", required=True,
                   help="mixsup build directory holding bench/torch_peer_io")
    p.add_argument("--weights", required=True, help="mixsup frozen weights file (.mixsupw)")
    p.add_argument("--frames", type=int, default=2, help="synthetic frames to compare (default 2)")
    p.add_argument("--seed", type=int, default=3, help="seed of the first frame (default 3)")
    p.add_argument("--runs", type=int, default=20,
                   help="timed runs per round and side (default 20)")
    p.add_argument("--rounds", type=int, default=3,
                   help="interleaved rounds mixsup / torch NCHW / torch channels_last (default 3)")
    p.add_argument("--tolerance", type=float, default=1e-3,
                   help="largest max abs diff accepted (default 1e-3)")
    p.add_argument("--breakdown", action="store_true",
                   help="also print median time per stage, mixsup (torch_peer_io --breakdown) "
                        "next to the faster torch variant")
    p.add_argument("--work", help="directory for the dumped tensors (default: a temporary one)")
    a = p.parse_args()
    if not 1 <= a.frames <= 100 or a.runs < 1 or a.rounds < 1 or a.tolerance <= 0:
        p.error("need 1 <= --frames <= 100, --runs >= 1, --rounds >= 1, --tolerance > 0")

    io_bin = os.path.join(a.build, "bench", "torch_peer_io")
    if not os.access(io_bin, os.X_OK):
        sys.exit(f"torch_peer: {io_bin} not found: build the torch_peer_io target first")
    torch.set_num_threads(1)
    torch.set_num_interop_threads(1)

    arch, config, tensors = read_weights(a.weights)
    if arch != ARCHITECTURE:
        raise PeerError(f"{a.weights}: architecture '{arch}', expected '{ARCHITECTURE}'")
    nets = {"torch NCHW": PeerNetwork(config, tensors, channels_last=False),
            "torch channels_last": PeerNetwork(config, tensors, channels_last=True)}
    print(f"torch {torch.__version__}, numpy {np.__version__}, "
          f"torch threads {torch.get_num_threads()}/{torch.get_num_interop_threads()}")
    print(f"BLAS: {loaded_blas()}")

    with tempfile.TemporaryDirectory(prefix="torch_peer.") as tmp:
        work = a.work or tmp
        dump = os.path.join(work, "dump")
        r = subprocess.run([io_bin, "--weights", a.weights, "--out", dump, "--frames",
                            str(a.frames), "--seed", str(a.seed)], capture_output=True, text=True,
                           check=False)
        if r.returncode != 0:
            raise PeerError(f"torch_peer_io failed ({r.returncode}): {r.stderr.strip()}")
        with open(os.path.join(dump, "manifest.json"), encoding="utf-8") as f:
            manifest = json.load(f)

        # 1. Same outputs.
        worst = 0.0
        print("\n| frame | variant | output | max abs diff | max rel diff | "
              "max abs / max |output| |")
        print("|---|---|---|---|---|---|")
        inputs = None
        for frame in manifest["frames"]:
            fdir = os.path.join(dump, frame["dir"])
            inputs = peer_inputs(fdir, frame, nets["torch NCHW"].width)
            for vname, net in nets.items():
                with torch.inference_mode():
                    heat, reg = net.forward(*inputs)
                for oname, out in (("heatmap", heat), ("regression", reg)):
                    mine = out.permute(0, 2, 3, 1).contiguous().numpy()  # NCHW -> mixsup's NHWC
                    ref = load_raw(fdir, frame["outputs"][oname])
                    max_abs, max_rel, rel_range = compare(oname, mine, ref)
                    worst = max(worst, max_abs)
                    print(f"| seed {frame['seed']} ({frame['points_kept']} points, "
                          f"{frame['pillars']} pillars) | {vname} | {oname} {list(ref.shape)} | "
                          f"{max_abs:.3g} | {max_rel:.3g} | {rel_range:.3g} |")
        if worst > a.tolerance:
            print(f"\nFAIL: max abs diff {worst:.6g} > tolerance {a.tolerance:g}")
            return 1
        print(f"\noutputs match: max abs diff {worst:.3g} <= {a.tolerance:g}")

        # 2. Timing on the last frame, interleaved rounds.
        last = manifest["frames"][-1]
        times = {"mixsup": [], **{k: [] for k in nets}}
        mixsup_mins = []
        for rnd in range(a.rounds):
            med, mn = time_mixsup(io_bin, a.weights, os.path.join(work, "timing"), last["seed"],
                                  a.runs)
            times["mixsup"].append(med)
            mixsup_mins.append(mn)
            line = [f"round {rnd + 1}: mixsup {med:.2f}"]
            for vname, net in nets.items():
                ms = time_torch(net, inputs, a.runs)
                times[vname].append((statistics.median(ms), min(ms)))
                line.append(f"{vname} {statistics.median(ms):.2f}")
            print("  " + ", ".join(line) + " ms (medians)")

    mix_med = statistics.median(times["mixsup"])
    mix_min = min(mixsup_mins)
    rows = [("mixsup (torch_peer_io)", mix_med, mix_min)]
    for vname in nets:
        rows.append((vname, statistics.median(m for m, _ in times[vname]),
                     min(mn for _, mn in times[vname])))
    best = min(rows[1:], key=lambda r: r[1])
    print(f"\nnetwork only, 1 thread, frame seed {last['seed']} ({last['points_kept']} points, "
          f"{last['pillars']} pillars), {a.rounds} interleaved rounds x {a.runs} runs "
          f"(median of round medians, min of all runs)")
    print("| implementation | median ms | min ms | ratio torch/mixsup |")
    print("|---|---|---|---|")
    for name, med, mn in rows:
        ratio = "1.00" if name.startswith("mixsup") else f"{med / mix_med:.2f}"
        print(f"| {name} | {med:.2f} | {mn:.2f} | {ratio} |")
    print(f"faster torch variant: {best[0]}; ratio torch/mixsup = {best[1] / mix_med:.2f}")
    if a.breakdown:
        with tempfile.TemporaryDirectory(prefix="torch_peer.") as tmp:
            mine = mixsup_breakdown(io_bin, a.weights, tmp, last["seed"], a.runs)
        theirs = torch_breakdown(nets[best[0]], inputs, a.runs)
        if set(mine) != set(theirs):
            raise PeerError(f"stage names differ: mixsup {sorted(mine)}, torch {sorted(theirs)}")
        print(f"\nper stage, median ms of {a.runs} runs each (timed node by node: the sums differ "
              "a little from the network's own time)")
        print(f"| stage | mixsup ms | {best[0]} ms | ratio torch/mixsup |")
        print("|---|---|---|---|")
        for name, ms in theirs.items():
            print(f"| {name} | {mine[name]:.2f} | {ms:.2f} | {ms / mine[name]:.2f} |")
        total_m, total_t = sum(mine.values()), sum(theirs.values())
        print(f"| sum | {total_m:.2f} | {total_t:.2f} | {total_t / total_m:.2f} |")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except PeerError as e:
        sys.exit(f"torch_peer: {e}")
