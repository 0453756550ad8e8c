"""Before/after check of a change: the headline figures and file hashes of the default scenario's 3-DoF and
6-DoF truth, the v2-AoA scenario's 6-DoF truth and a default dataset (seed 1), and their comparison.

Run:     PYTHONPATH=<checkout> python benchmarks/figures.py OUTDIR [--quick]   (--quick: no 6-DoF, ~1 min)
Compare: python benchmarks/figures.py --compare OUTDIR_BEFORE OUTDIR_AFTER
(a shape-only change should print "0 differ" for every run; PNGs, manifest.json and summary.json, which
carry times and versions, are left out of the hashes)"""
import hashlib, json, sys, time
from pathlib import Path


def digest(folder):
    out = {}
    for p in sorted(Path(folder).rglob("*")):
        if p.is_file() and p.suffix not in (".png",) and p.name not in ("manifest.json", "summary.json"):
            out[str(p.relative_to(folder))] = hashlib.sha256(p.read_bytes()).hexdigest()[:16]
    return out


def main(outdir, quick):
    import hsds_mj
    outdir = Path(outdir); outdir.mkdir(parents=True, exist_ok=True)
    runs = [("v31_3dof", None, 3)]
    if not quick:
        runs += [("v31_6dof", None, 6), ("v2aoa_6dof", "huygens_hsds_v2_aoa", 6)]
    res = {}
    for name, scen, dof in runs:
        t = time.time()
        sc = hsds_mj.load_scenario(Path(hsds_mj.__file__).parent / "scenarios" / f"{scen}.toml") if scen else None
        r = hsds_mj.simulate(sc, out=outdir / name, dof=dof, overwrite=True)
        s = {k: (float(v) if isinstance(v, (int, float)) else str(v)) for k, v in r.summary.items()}
        ev = {k: float(v) for k, v in r.events.items()} if isinstance(r.events, dict) else str(r.events)
        res[name] = {"summary": s, "events": ev, "files": digest(outdir / name), "wall_s": time.time() - t}
        print(name, f"{time.time()-t:.1f}s", file=sys.stderr)
    g = hsds_mj.generate(out=outdir / "dataset3", seed=1, dof=3, overwrite=True)
    res["dataset3"] = {"files": digest(g)}
    (outdir / "figures.json").write_text(json.dumps(res, indent=1, sort_keys=True, default=str))


def compare(a, b):
    A = json.loads((Path(a) / "figures.json").read_text()); B = json.loads((Path(b) / "figures.json").read_text())
    for run in sorted(set(A) & set(B)):
        fa, fb = A[run]["files"], B[run]["files"]
        diff = [k for k in sorted(set(fa) | set(fb)) if fa.get(k) != fb.get(k)]
        print(f"{run}: {len(fa)} files, {len(diff)} differ: {diff[:12]}")
        for key in ("summary", "events"):
            if key in A[run] and isinstance(A[run][key], dict):
                for k, va in A[run][key].items():
                    vb = B[run][key].get(k)
                    if va != vb:
                        print(f"   {key}.{k}: {va} -> {vb}")


if __name__ == "__main__":
    if sys.argv[1] == "--compare":
        compare(sys.argv[2], sys.argv[3])
    else:
        main(sys.argv[1], "--quick" in sys.argv)
