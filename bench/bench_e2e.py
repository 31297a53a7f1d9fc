#!/usr/bin/python3
"""End-to-end benchmark: whole processes of sphmap and of the tools a user would pick instead, on
generated inputs, with each output's error against the analytic ground truth.

    /usr/bin/python3 bench/bench_e2e.py                       # everything, median of 5
    /usr/bin/python3 bench/bench_e2e.py --repeats 3 --cases convert2048,info
    /usr/bin/python3 bench/bench_e2e.py --sphmap /path/to/other/build/bin/sphmap   # another build

Peers (each missing one is named with its Debian package and left out):
  - Hugin's nona (hugin-tools), spline36, float TIFF out. nona clamps float input to 1, so it
    reads a copy of the input divided by its maximum (and mirrored: its 360° equisolid fisheye is
    the sphere map seen from inside); its output is scaled back before the error is taken. Both
    copies are made beforehand and are not timed.
  - bench/peer_remap.py: NumPy + OpenCV cv2.remap (bilinear) + OpenImageIO, on /usr/bin/python3
    (python3-numpy, python3-opencv, python3-openimageio).
  - oiiotool (openimageio-tools): the pure I/O of the same job (read the input, write an output
    of the output's size), and --stats for `sphmap info`.

Inputs (made once by build/bin/bench_e2e_data in --data, default build/e2e): the analytic
environment of bench_convert averaged over each texel of a 2048×1024 and a 4096×2048 latlong;
the truths are the same environment (blurred in closed form for the blur cases) averaged over
each texel of the sphere map. Error: solid-angle-weighted relative RMSE over the sphere.

Timing: wall time of the whole process (fork to exit) and its CPU time (user + system, all
threads), median of --repeats runs after one untimed warm-up run of each command. No test
asserts on these times.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_timed(cmd, env=None):
    """Runs cmd (a list) and returns (wall s, cpu s); raises on a non-zero exit."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError("%s exited %d: %s" % (" ".join(cmd), p.returncode, err.strip()[-500:]))
    return wall, usage.ru_utime + usage.ru_stime


def median_times(cmd, repeats, env=None):
    run_timed(cmd, env)  # warm-up: page cache, lazy binding
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = run_timed(cmd, env)
        walls.append(w)
        cpus.append(c)
    return statistics.median(walls), statistics.median(cpus)


def error_of(data_tool, out, truth, scale=None, mirror=False):
    cmd = [data_tool, "error", out, truth]
    if scale is not None:
        cmd += ["--scale", str(scale)]
    if mirror:
        cmd.append("--mirror")
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("error of %s: %s" % (out, r.stderr.strip()))
    return float(r.stdout.strip())


def have_python_peer():
    r = subprocess.run(["/usr/bin/python3", "-c", "import numpy, cv2, OpenImageIO"], capture_output=True)
    return r.returncode == 0


def nona_project(path, src, w, n):
    """A nona project: one equirectangular input, a 360° equisolid fisheye output (the sphere
    map, mirrored), spline36 (m i2), float TIFF without compression."""
    with open(path, "w") as f:
        f.write('p f15 w%d h%d v360 E0 R0 n"TIFF c:NONE"\n' % (n, n))
        f.write("m i2\n")
        f.write('i w%d h%d f4 v360 r0 p0 y0 E0 Eev0 Er1 Eb1 Ra0 Rb0 Rc0 Rd0 Re0 Va1 Vb0 Vc0 Vd0 Vx0 Vy0 n"%s"\n'
                % (w, w // 2, src))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build folder (bin/sphmap, bin/bench_e2e_data)")
    ap.add_argument("--sphmap", help="the sphmap binary to time (default: BUILD/bin/sphmap)")
    ap.add_argument("--data", help="folder for the inputs and outputs (default: BUILD/e2e)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="--threads for sphmap (0 = all cores)")
    ap.add_argument("--cases", default="convert4096,convert2048,blur,info",
                    help="comma-separated: convert4096, convert2048, blur, info")
    ap.add_argument("--sphmap-args", default="", help="extra options for every sphmap convert/blur (e.g. '--compression zip')")
    ap.add_argument("--json", help="also write the rows as JSON to this file")
    a = ap.parse_args()

    sphmap = a.sphmap or os.path.join(a.build, "bin", "sphmap")
    data_tool = os.path.join(a.build, "bin", "bench_e2e_data")
    data = a.data or os.path.join(a.build, "e2e")
    for p in (sphmap, data_tool):
        if not os.access(p, os.X_OK):
            sys.exit("bench_e2e: %s is missing (build it: ninja -C build sphmap_cli bench_e2e_data)" % p)
    subprocess.run([data_tool, "make", data], check=True, stdout=subprocess.DEVNULL)
    d = lambda name: os.path.join(data, name)
    missing = []
    nona = shutil.which("nona")
    if not nona:
        missing.append("nona (apt-get install hugin-tools)")
    oiiotool = shutil.which("oiiotool")
    if not oiiotool:
        missing.append("oiiotool (apt-get install openimageio-tools)")
    python_peer = have_python_peer()
    if not python_peer:
        missing.append("the NumPy + OpenCV script (apt-get install python3-numpy python3-opencv python3-openimageio)")
    for m in missing:
        print("bench_e2e: left out: %s" % m)
    cases = a.cases.split(",")
    extra = a.sphmap_args.split()
    threads = ["--threads", str(a.threads)]
    rows = []

    def add(case, what, cmd, out=None, truth=None, scale=None, mirror=False, ref=None):
        wall, cpu = median_times(cmd, a.repeats)
        err = error_of(data_tool, out, truth, scale, mirror) if truth else None
        size = os.path.getsize(out) if out and os.path.exists(out) else None
        rows.append({"case": case, "what": what, "wall_s": wall, "cpu_s": cpu, "rel_rmse": err, "bytes": size,
                     "command": " ".join(cmd), "ref": ref})
        print("  %-44s %7.3f s wall %7.3f s cpu %10s %9s" % (
            what, wall, cpu, "%.2e" % err if err is not None else "-", "%.1f MB" % (size / 1e6) if size else "-"),
            flush=True)

    print("bench_e2e: %s, %d cores, median of %d, load average %.1f" % (
        sphmap, os.cpu_count(), a.repeats, os.getloadavg()[0]))
    for case in cases:
        if case in ("convert4096", "convert2048"):
            w = 4096 if case == "convert4096" else 2048
            n = w // 2
            src, truth = d("latlong_%d.exr" % w), d("truth_sphere_%d.exr" % n)
            print("%s: latlong %d×%d → sphere %d²" % (case, w, w // 2, n))
            none = ["--compression", "none"]
            for f, more in (("bilinear", []), ("area", []), ("bilinear", none), ("area", none)):
                out = d("out_sphmap_%s%s_%d.exr" % (f, "_".join([""] + more), n))
                add(case, " ".join(["sphmap convert --filter", f] + more),
                    [sphmap, "convert", src, "-o", out, "--to", "sphere", "--size", str(n), "--filter", f, "-q"]
                    + more + threads + extra, out, truth)
            if python_peer:
                out = d("out_numpy_%d.exr" % n)
                add(case, "NumPy + cv2.remap + OIIO (bilinear)",
                    ["/usr/bin/python3", os.path.join(ROOT, "bench", "peer_remap.py"), src, out, str(n)], out, truth)
            if nona:
                pto = d("nona_%d.pto" % w)
                nona_project(pto, d("nona_%d.tif" % w), w, n)
                prefix = d("out_nona_%d" % n)
                with open(d("scale_%d.txt" % w)) as f:
                    scale = float(f.read())
                add(case, "nona spline36 (float TIFF)", [nona, "-o", prefix, "-m", "TIFF", "-p", "FLOAT", pto],
                    prefix + ".tif", truth, scale)
            if oiiotool:
                out = d("out_oiiotool_%d.exr" % n)
                add(case, "oiiotool read + write (I/O only)",
                    [oiiotool, src, "--ch", "R,G,B", "--cut", "%dx%d+0+0" % (n, n), "-o", out], out)
        elif case == "blur":
            src = d("latlong_2048.exr")
            print("blur: latlong 2048×1024 → sphere 512²")
            out = d("out_convert_512.exr")
            add(case, "sphmap convert (area)", [sphmap, "convert", src, "-o", out, "--to", "sphere", "--size", "512", "-q"]
                + threads + extra, out, d("truth_sphere_512.exr"))
            for sigma in (16, 4):
                out = d("out_blur%d_512.exr" % sigma)
                add(case, "sphmap blur --sigma %d" % sigma,
                    [sphmap, "blur", src, "-o", out, "--sigma", str(sigma), "--to", "sphere", "--size", "512", "-q"]
                    + threads + extra, out, d("truth_blur%d_sphere_512.exr" % sigma))
        elif case == "info":
            src = d("latlong_2048.exr")
            print("info: a 2048×1024 float EXR, every pixel read")
            add(case, "sphmap info", [sphmap, "info", src] + threads)
            if oiiotool:
                add(case, "oiiotool --stats", [oiiotool, "--stats", src])
            add(case, "sphmap --version (start-up alone)", [sphmap, "--version"])
        else:
            sys.exit("bench_e2e: unknown case '%s'" % case)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
