"""Writes the MuJoCo scene of the comparison from our simulator's own facts.

Usage: python gen_scene.py FACTS.json OUT_DIR

FACTS.json is written by `insideout bench --vs-mujoco` from `EnvConfig::default()` (the UR10's
standard-DH parameters, its link capsules and masses, the base cylinder, the floor slab, the
servo gains, the 48 rangers' mounts and cone pattern, the person's capsule, the start pose), so
nothing here restates a number of env/: the MuJoCo scene cannot drift from ours. Writes
OUT_DIR/scene_rangers.xml (48 rangefinder sensors) and OUT_DIR/scene_norangers.xml (the same
scene and sites without the sensors).

Mapping, with the reasons:
- Body i (1..6) carries DH frame i, so a link's capsules, a ranger's origin and its rays are
  the same numbers in both simulators. Its pose in body i-1 at zero angle is the DH transform
  Tz(d)·Tx(a)·Rx(alpha); the hinge turns about frame i-1's z axis, written in body i's frame.
- Each link's first capsule carries the link's mass and MuJoCo derives the inertia from its
  shape, as rapier does from our collider; further capsules add shape only (density 0).
- The servos: ours are a joint spring and damper whose gains are accelerations (stiffness 1/s^2,
  damping 1/s) scaled by each joint's effective inertia (1 / diag(M^-1)), re-scaled every
  physics step. Here they are a position actuator (kp) plus joint damping, scaled once by the
  effective inertia at the start pose, which MuJoCo itself computes below. MuJoCo's Euler
  integrator treats joint damping implicitly, as rapier's multibody treats our springs.
- No contacts: our world puts every collider in a group that filters all others (the arm and
  the person pass through each other, as in the paper), so no geom here collides either
  (contype = conaffinity = 0). Rays see every geom but the sensor's own body in both.
- Our floor is a slab (rapier's cuboid); here it is a plane at its top face, as a MuJoCo scene
  writes a floor: the rays' returns are the same (the slab's sides lie beyond the rangers'
  reach), and MuJoCo's ray test against a plane is its cheapest (a box made every ray about
  20-30 % dearer in our measurement), so the comparison does not handicap MuJoCo.
- A ranger is a site whose frame is the sensor frame (z along the centre ray, x along the
  link axis): MuJoCo's rangefinder casts along the site's z; the cone's rays in that frame,
  the same for every sensor, are stored in the model as the numeric `tof_pattern`.
"""
import json
import math
import os
import sys

import mujoco
import numpy as np


def fmt(v):
  return " ".join(f"{x:.9g}" for x in v)


def dh_body_pose(d, a, alpha):
  """Body i's pos and quat in body i-1 at zero joint angle: Tz(d) Tx(a) Rx(alpha)."""
  return (a, 0.0, d), (math.cos(alpha / 2), math.sin(alpha / 2), 0.0, 0.0)


def hinge_in_child(d, a, alpha):
  """Frame i-1's origin and z axis seen from frame i (the inverse of the DH transform)."""
  s, c = math.sin(alpha), math.cos(alpha)
  return (-a, -d * s, -d * c), (0.0, s, c)


def cross(u, v):
  return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def scene_xml(facts, kp, damping, with_sensors):
  dh, links, sensors = facts["dh"], facts["links"], facts["sensors"]
  human, floor, base = facts["human"], facts["floor"], facts["base"]
  n = len(links)
  sites = {i: [] for i in range(1, n + 1)}
  for k, s in enumerate(sensors["mounts"]):
    # xyaxes = (up, dir x up): MuJoCo takes z = x cross y = dir, the centre ray.
    y = cross(s["dir"], s["up"])
    sites[s["link"]].append(
        f'<site name="tof_{k:02d}" pos="{fmt(s["origin"])}" xyaxes="{fmt(s["up"])} {fmt(y)}"/>')

  def body(i, indent):
    pad = " " * indent
    pos, quat = dh_body_pose(dh["d"][i - 1], dh["a"][i - 1], dh["alpha"][i - 1])
    jpos, jaxis = hinge_in_child(dh["d"][i - 1], dh["a"][i - 1], dh["alpha"][i - 1])
    link = links[i - 1]
    lines = [f'{pad}<body name="{link["name"]}" pos="{fmt(pos)}" quat="{fmt(quat)}">',
             f'{pad}  <joint name="j{i}" pos="{fmt(jpos)}" axis="{fmt(jaxis)}" damping="{damping[i - 1]:.9g}"/>']
    for c, cap in enumerate(link["capsules"]):
      mass = f'mass="{link["mass"]:.9g}"' if c == 0 else 'density="0"'
      lines.append(f'{pad}  <geom type="capsule" fromto="{fmt(cap["a"])} {fmt(cap["b"])}" '
                   f'size="{cap["radius"]:.9g}" {mass}/>')
    lines += [f"{pad}  {s}" for s in sites[i]]
    if i < n:
      lines.append(body(i + 1, indent + 2))
    lines.append(f"{pad}</body>")
    return "\n".join(lines)

  c, e = floor["centre"], floor["half_extents"]
  top = (c[0], c[1], c[2] + e[2])
  hz = human["height"] / 2
  half = hz - human["radius"]
  hx, hy = human["start"]
  q0 = fmt(facts["start_q"])
  actuators = "\n".join(f'    <position name="servo{i}" joint="j{i}" kp="{kp[i - 1]:.9g}"/>'
                        for i in range(1, n + 1))
  rangefinders = "\n".join(
      f'    <rangefinder name="rf_{k:02d}" site="tof_{k:02d}" cutoff="{sensors["max_range"]:.9g}"/>'
      for k in range(len(sensors["mounts"])))
  sensor_block = f"  <sensor>\n{rangefinders}\n  </sensor>\n" if with_sensors else ""
  pattern = fmt(x for ray in sensors["pattern"] for x in ray)
  return f"""<mujoco model="insideout_ur10_tof">
  <!-- Generated by benches/mujoco/gen_scene.py from `insideout bench --vs-mujoco`'s facts.json:
       do not edit. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{facts["dt"]:.9g}" gravity="0 0 {-facts["gravity"]:.9g}" integrator="Euler"/>
  <default>
    <geom contype="0" conaffinity="0"/>
    <site size="0.005"/>
  </default>
  <custom>
    <numeric name="tof_pattern" data="{pattern}"/>
    <numeric name="tof_max_range" data="{sensors["max_range"]:.9g}"/>
  </custom>
  <worldbody>
    <geom name="floor" type="plane" pos="{fmt(top)}" size="{fmt(floor["half_extents"][:2])} 1"/>
    <body name="base">
      <geom name="base" type="cylinder" pos="0 0 {base["height"] / 2:.9g}" size="{base["radius"]:.9g} {base["height"] / 2:.9g}"/>
{body(1, 6)}
    </body>
    <body name="human" mocap="true" pos="{hx:.9g} {hy:.9g} {hz:.9g}">
      <geom name="human" type="capsule" size="{human["radius"]:.9g} {half:.9g}"/>
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
{sensor_block}  <keyframe>
    <key name="start" qpos="{q0}" ctrl="{q0}" mpos="{hx:.9g} {hy:.9g} {hz:.9g}" mquat="1 0 0 0"/>
  </keyframe>
</mujoco>
"""


def effective_inertias(facts):
  """1 / diag(M^-1) at the start pose: the inertia each joint's servo moves, the others free."""
  n = len(facts["links"])
  m = mujoco.MjModel.from_xml_string(scene_xml(facts, [1.0] * n, [0.0] * n, False))
  d = mujoco.MjData(m)
  d.qpos[:] = facts["start_q"]
  mujoco.mj_forward(m, d)
  full = np.zeros((m.nv, m.nv))
  mujoco.mj_fullM(m, d, full)  # the pinned 4.x signature (3.x took d.qM)
  return 1.0 / np.diag(np.linalg.inv(full))


def main():
  if len(sys.argv) != 3:
    sys.exit(__doc__.split("\n\n")[1])
  facts_path, out = sys.argv[1], sys.argv[2]
  with open(facts_path) as f:
    facts = json.load(f)
  inertia = effective_inertias(facts)
  kp = [facts["servo"]["stiffness"] * i for i in inertia]
  damping = [facts["servo"]["damping"] * i for i in inertia]
  os.makedirs(out, exist_ok=True)
  for name, with_sensors in (("scene_rangers.xml", True), ("scene_norangers.xml", False)):
    xml = scene_xml(facts, kp, damping, with_sensors)
    mujoco.MjModel.from_xml_string(xml)  # fail here, with MuJoCo's message, not in the C loop
    with open(os.path.join(out, name), "w") as f:
      f.write(xml)


if __name__ == "__main__":
  main()
