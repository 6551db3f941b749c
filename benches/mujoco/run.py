"""Runs the MuJoCo side of `insideout bench --vs-mujoco`; README.md beside this file explains it.

Usage: python3 run.py --work DIR [--venv DIR] [--seconds S] [--reps N]

DIR holds facts.json and workload.bin, written by `insideout bench --vs-mujoco` from our env
(the scene's facts and the trajectories both simulators follow). This script, standard library
only:
  1. creates a venv (default: target/mujoco-venv of the repository) with the pinned mujoco
     wheel from PyPI, once;
  2. writes the scene from the facts (gen_scene.py, in the venv: it asks MuJoCo for the arm's
     inertia to scale the servo gains);
  3. compiles bench.c with the system C compiler ($CC, else cc, gcc or clang) against the
     wheel's own headers and libmujoco;
  4. runs it and writes DIR/results.json, which `insideout bench` reads.
Progress and errors go to stderr; an error says what to install.
"""
import argparse
import glob
import json
import os
import platform
import shutil
import subprocess
import sys

# The MuJoCo the figures are measured with. 4.0.1 is the release the comparison was first
# measured against, so figures stay comparable across runs; change it deliberately, and say so
# beside the figures it gives.
MUJOCO_VERSION = "4.0.1"

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def fail(msg):
  sys.exit(f"benches/mujoco/run.py: {msg}")


def log(msg):
  print(f"[mujoco] {msg}", file=sys.stderr, flush=True)


def venv_python(venv):
  for rel in ("bin/python", "Scripts/python.exe"):
    p = os.path.join(venv, rel)
    if os.path.exists(p):
      return p
  return None


def installed_version(py):
  out = subprocess.run([py, "-c", "import mujoco; print(mujoco.__version__)"],
                       capture_output=True, text=True)
  return out.stdout.strip() if out.returncode == 0 else None


def ensure_venv(venv):
  py = venv_python(venv)
  if py is None:
    log(f"creating {venv} (once)")
    r = subprocess.run([sys.executable, "-m", "venv", venv])
    py = venv_python(venv)
    if r.returncode != 0 or py is None:
      fail(f"`{sys.executable} -m venv {venv}` failed: install Python 3's venv module "
           "(Debian/Ubuntu: apt-get install python3-venv), remove the half-made folder, and retry")
  if installed_version(py) != MUJOCO_VERSION:
    log(f"installing mujoco=={MUJOCO_VERSION} from PyPI into {venv} (once)")
    r = subprocess.run([py, "-m", "pip", "install", "--quiet", f"mujoco=={MUJOCO_VERSION}"])
    if r.returncode != 0 or installed_version(py) != MUJOCO_VERSION:
      fail(f"pip could not install mujoco=={MUJOCO_VERSION} into {venv}: it needs PyPI "
           "(network) and a platform the wheel is built for (Linux x86-64/aarch64, macOS, Windows)")
  return py


def find_cc():
  for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
    if cc and shutil.which(cc):
      return cc
  fail("no C compiler found: install one (Debian/Ubuntu: apt-get install gcc) or set CC")


def mujoco_paths(py):
  """The wheel's include folder and libmujoco: bench.c links the exact library PyPI ships."""
  out = subprocess.run([py, "-c", "import mujoco, os; print(os.path.dirname(mujoco.__file__))"],
                       capture_output=True, text=True, check=True).stdout.strip()
  libs = sorted(glob.glob(os.path.join(out, "libmujoco.so*")) +
                glob.glob(os.path.join(out, "libmujoco*.dylib")))
  if not libs or not os.path.exists(os.path.join(out, "include", "mujoco", "mujoco.h")):
    fail(f"the mujoco wheel in {out} has no libmujoco or headers to link the C loop against")
  return os.path.join(out, "include"), libs[0]


def cpu_name():
  try:
    with open("/proc/cpuinfo") as f:
      for line in f:
        if line.startswith("model name"):
          return line.split(":", 1)[1].strip()
  except OSError:
    pass
  return platform.processor() or platform.machine()


def main():
  ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
  ap.add_argument("--work", required=True, help="folder with facts.json and workload.bin")
  ap.add_argument("--venv", default=os.path.join(REPO, "target", "mujoco-venv"))
  ap.add_argument("--seconds", type=float, default=0.5, help="timing per figure, over all reps")
  ap.add_argument("--reps", type=int, default=5)
  a = ap.parse_args()
  if sys.version_info < (3, 9):
    fail(f"Python 3.9 or newer is needed, this is {platform.python_version()}")
  facts_path = os.path.join(a.work, "facts.json")
  if not os.path.exists(facts_path):
    fail(f"{facts_path} is missing: run `cargo run --release -- bench --vs-mujoco`, which writes it")
  with open(facts_path) as f:
    facts = json.load(f)
  workload = os.path.join(a.work, facts["workload"]["file"])

  cc = find_cc()  # before the venv: a missing compiler should not wait for pip
  py = ensure_venv(os.path.abspath(a.venv))
  r = subprocess.run([py, os.path.join(HERE, "gen_scene.py"), facts_path, a.work])
  if r.returncode != 0:
    fail("gen_scene.py could not write the scene (MuJoCo's message above)")
  include, lib = mujoco_paths(py)
  exe = os.path.join(a.work, "bench")
  # The library by its path (not -l) and an rpath to its folder: the wheel's file name carries
  # its version, and nothing needs installing system-wide.
  cmd = [cc, "-O2", "-std=c11", "-D_POSIX_C_SOURCE=199309L", "-o", exe,
         os.path.join(HERE, "bench.c"), f"-I{include}", lib,
         f"-Wl,-rpath,{os.path.dirname(lib)}", "-lm"]
  r = subprocess.run(cmd)
  if r.returncode != 0:
    fail(f"compiling bench.c failed: {' '.join(cmd)}")
  steps, reps = facts["workload"]["steps"], a.reps
  log(f"timing MuJoCo {MUJOCO_VERSION}: {reps} reps of {a.seconds / reps:.3g} s per figure")
  out = subprocess.run([exe, os.path.join(a.work, "scene_norangers.xml"),
                        os.path.join(a.work, "scene_rangers.xml"), workload, str(steps),
                        str(reps), str(a.seconds / reps)], capture_output=True, text=True)
  if out.returncode != 0:
    fail(f"the C loop failed:\n{out.stderr}")
  res = json.loads(out.stdout)
  cc_version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
  res["machine"] = {
      "cpu": cpu_name(),
      "compiler": cc_version.splitlines()[0] if cc_version else cc,
      "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
  }
  path = os.path.join(a.work, "results.json")
  with open(path, "w") as f:
    json.dump(res, f, indent=1)
  log(f"wrote {path}")


if __name__ == "__main__":
  main()
