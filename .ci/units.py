#!/usr/bin/env python3
"""Count the compilation units that a sequence of cargo commands needs, and how many each one adds
to those the commands before it built: the compilation a cold CI run repeats. Nothing is
compiled: it reads `cargo +nightly ... -Z unstable-options --unit-graph` (needs a nightly
toolchain; not a CI step). A unit is identified as Cargo's artifact hash is: package, target,
mode, features, profile settings (not the profile's name: `bench` shares `release`'s artifacts
when their settings are equal) and, recursively, its dependencies.
Usage, from the repository: python3 .ci/units.py .ci/units-steps.txt
(lines: "label<TAB>cargo arguments"; .ci/units-steps.txt lists the builds of .ci/run in order)."""
import hashlib, json, os, subprocess, sys

def units(args, env):
    out = subprocess.run(["cargo", "+nightly"] + args + ["-Z", "unstable-options", "--unit-graph"],
                         capture_output=True, text=True, env=env)
    if out.returncode:
        sys.exit(f"failed: {args}\n{out.stderr}")
    g = json.loads(out.stdout)
    us = g["units"]
    memo = {}
    def key(i):
        if i in memo:
            return memo[i]
        u = us[i]
        prof = dict(u["profile"]); prof.pop("name", None)
        own = json.dumps([u["pkg_id"], u["target"]["name"], u["target"]["kind"], u["mode"],
                          sorted(u["features"]), prof, u.get("platform")], sort_keys=True)
        deps = sorted(key(d["index"]) + d.get("extern_crate_name", "") for d in u["dependencies"])
        memo[i] = hashlib.sha1((own + "|".join(deps)).encode()).hexdigest()
        return memo[i]
    return {key(i): us[i]["pkg_id"].split("#")[-1] + " " + us[i]["mode"] for i in range(len(us))}

seen = {}
total = 0
for line in open(sys.argv[1]):
    line = line.rstrip("\n")
    if not line or line.startswith("#"):
        continue
    label, args = line.split("\t")
    env = dict(os.environ)
    a = args.split()
    while a and "=" in a[0]:
        k, v = a.pop(0).split("=", 1); env[k] = v
    u = units(a, env)
    new = {k: v for k, v in u.items() if k not in seen}
    seen.update(new)
    # run-custom-build units and the final links are cheap; count compiles (mode build/check/doc)
    n_new = sum(1 for v in new.values() if not v.endswith("run-custom-build"))
    total += n_new
    print(f"{label:45s} units {len(u):4d}  new {n_new:4d}  cumulative {total:4d}")
