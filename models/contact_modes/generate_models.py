"""Writes the SDF models of thesis Table 4.1 (section 4.8) and prints their standing poses.

    python models/contact_modes/generate_models.py

Primitive shapes only; only the contact geometry collides (the cube, the slabs, the feet and
the fingertip), so SceneGraph finds exactly the contacts of the thesis' examples:
- `cube.sdf`: unit cube (Box-#); `slab.sdf`: 10 x 10 x 1 box used as ground and walls (Drake
  cannot take signed distances between a HalfSpace and a Box).
- `quadruped.sdf`: floating trunk and four legs of hip roll, hip pitch and knee (18 DoF), a
  point (small sphere) foot per leg.
- `arm.sdf`: a 7-DoF arm of alternating z/y revolute joints (KUKA-like), a sphere fingertip.
- `humanoid.sdf`: floating pelvis, two 3-DoF arms and two 6-DoF legs (24 DoF); each foot has
  a heel and a toe sphere (two contacts per foot).
"""

from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
FOOT_RADIUS = 0.02
QUAD_LEG = 0.25  # thigh and shank length of the quadruped (m)
QUAD_HIP_PITCH = math.pi / 3  # standing pose: hip pitch t, knee -2 t (foot under the hip)
HUMANOID_LEG = 0.4  # thigh and shank length of the humanoid (m)
HUMANOID_BEND = 0.3  # standing pose: hip pitch -t, knee 2 t, ankle pitch -t (foot flat)
ARM_LINKS = (0.34, 0.4, 0.4, 0.15)  # base to j2, j2 to j4, j4 to j6, j6 to fingertip (m)
ARM_POSE = (0.0, 0.6, 0.0, 1.4, 0.0, math.pi - 2.0, 0.0)  # fingertip pointing down
ARM_BOX = 0.5  # side of the box under the fingertip (m)


def _inertial(mass: float, i: float) -> str:
    return (f"<inertial><mass>{mass}</mass><inertia><ixx>{i}</ixx><iyy>{i}</iyy><izz>{i}</izz>"
            "<ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>")


def _box(name: str, size: tuple, pose: tuple = (0, 0, 0), collide: bool = False,
         color: str = "0.6 0.6 0.7 1") -> str:
    geo = f"<geometry><box><size>{' '.join(map(str, size))}</size></box></geometry>"
    p = f"<pose>{' '.join(map(str, pose))} 0 0 0</pose>"
    out = f'<visual name="{name}">{p}{geo}<material><diffuse>{color}</diffuse></material></visual>'
    if collide:
        out += f'<collision name="{name}">{p}{geo}</collision>'
    return out


def _sphere(name: str, radius: float, pose: tuple, collide: bool = True) -> str:
    geo = f"<geometry><sphere><radius>{radius}</radius></sphere></geometry>"
    p = f"<pose>{' '.join(map(str, pose))} 0 0 0</pose>"
    out = f'<visual name="{name}">{p}{geo}<material><diffuse>0.9 0.5 0.1 1</diffuse></material>'
    out += "</visual>"
    if collide:
        out += f'<collision name="{name}">{p}{geo}</collision>'
    return out


def _link(name: str, pose: tuple, body: str, mass: float = 0.5, inertia: float = 0.01) -> str:
    return (f'<link name="{name}"><pose>{" ".join(map(str, pose))} 0 0 0</pose>'
            f"{_inertial(mass, inertia)}{body}</link>")


def _joint(name: str, parent: str, child: str, axis: str) -> str:
    return (f'<joint name="{name}" type="revolute"><parent>{parent}</parent><child>{child}</child>'
            f"<axis><xyz>{axis}</xyz><limit><lower>-3.2</lower><upper>3.2</upper></limit>"
            "</axis></joint>")


def _model(name: str, body: str, comment: str) -> str:
    return (f'<?xml version="1.0"?>\n<!-- {comment} Written by generate_models.py. -->\n'
            f'<sdf version="1.9">\n<model name="{name}">\n{body}\n</model>\n</sdf>\n')


def _chain(prefix: str, parent: str, origin: tuple, joints: list[tuple[str, str]],
           links: list[tuple[float, str]]) -> str:
    """Serial chain: joint j (name suffix, axis) at the start of link j, links along -z."""
    out, z = [], 0.0
    x0, y0, z0 = origin
    for (suffix, axis), (length, body) in zip(joints, links, strict=True):
        name = f"{prefix}_{suffix}"
        out.append(_link(f"{name}_link", (x0, y0, z0 + z), body, 0.3, 0.005))
        out.append(_joint(name, parent, f"{name}_link", axis))
        parent, z = f"{name}_link", z - length
    return "\n".join(out)


def quadruped() -> str:
    """Trunk 0.6 x 0.3 x 0.12 m; hips at (+-0.25, +-0.15); legs of two 0.25 m links."""
    parts = [_link("trunk", (0, 0, 0), _box("trunk", (0.6, 0.3, 0.12)), 5.0, 0.05)]
    seg = _box("seg", (0.03, 0.03, QUAD_LEG), (0, 0, -QUAD_LEG / 2))
    for leg, (x, y) in {"fl": (0.25, 0.15), "fr": (0.25, -0.15),
                        "hl": (-0.25, 0.15), "hr": (-0.25, -0.15)}.items():
        foot = seg + _sphere("foot", FOOT_RADIUS, (0, 0, -QUAD_LEG))
        parts.append(_chain(leg, "trunk", (x, y, 0),
                            [("hip_roll", "1 0 0"), ("hip_pitch", "0 1 0"), ("knee", "0 1 0")],
                            [(0.0, ""), (QUAD_LEG, seg), (QUAD_LEG, foot)]))
    return _model("quadruped", "\n".join(parts), "Quadruped of thesis Table 4.1: 18 DoF.")


def humanoid() -> str:
    """Pelvis-torso 0.3 x 0.3 x 0.5 m; legs of two 0.4 m links; feet with heel/toe spheres."""
    parts = [_link("pelvis", (0, 0, 0), _box("torso", (0.2, 0.3, 0.5), (0, 0, 0.2)), 10, 0.2)]
    leg = _box("seg", (0.05, 0.05, HUMANOID_LEG), (0, 0, -HUMANOID_LEG / 2))
    foot = (_box("sole", (0.22, 0.1, 0.03), (0.02, 0, -0.05))
            + _sphere("heel", FOOT_RADIUS, (-0.06, 0, -0.05))
            + _sphere("toe", FOOT_RADIUS, (0.1, 0, -0.05)))
    arm = _box("seg", (0.04, 0.04, 0.25), (0, 0, -0.125))
    for side, y in (("left", 0.1), ("right", -0.1)):
        parts.append(_chain(f"{side}_leg", "pelvis", (0, y, -0.1),
                            [("hip_yaw", "0 0 1"), ("hip_roll", "1 0 0"), ("hip_pitch", "0 1 0"),
                             ("knee", "0 1 0"), ("ankle_pitch", "0 1 0"), ("ankle_roll", "1 0 0")],
                            [(0, ""), (0, ""), (HUMANOID_LEG, leg), (HUMANOID_LEG, leg), (0, ""),
                             (0, foot)]))
    for side, y in (("left", 0.2), ("right", -0.2)):
        parts.append(_chain(f"{side}_arm", "pelvis", (0, y, 0.4),
                            [("shoulder_pitch", "0 1 0"), ("shoulder_roll", "1 0 0"),
                             ("elbow", "0 1 0")], [(0, ""), (0.25, arm), (0.25, arm)]))
    return _model("humanoid", "\n".join(parts), "Humanoid of thesis Table 4.1: 24 DoF.")


def arm() -> str:
    """Base link then 7 links; joints about z, y, z, y, z, y, z; fingertip sphere at the end."""
    h, l2, l3, tip = ARM_LINKS
    link = _box("seg", (0.06, 0.06, 0.2), (0, 0, 0.1))
    parts = [_link("base", (0, 0, 0), _box("base", (0.15, 0.15, h), (0, 0, h / 2)), 5, 0.05)]
    heights = [h, h, h + l2, h + l2, h + l2 + l3, h + l2 + l3, h + l2 + l3]
    axes = ["0 0 1", "0 1 0"] * 3 + ["0 0 1"]
    parent = "base"
    for j, (z, axis) in enumerate(zip(heights, axes, strict=True), start=1):
        body = link + (_sphere("fingertip", FOOT_RADIUS, (0, 0, tip)) if j == 7 else "")
        parts.append(_link(f"link{j}", (0, 0, z), body, 1.0, 0.01))
        parts.append(_joint(f"joint{j}", parent, f"link{j}", axis))
        parent = f"link{j}"
    return _model("arm", "\n".join(parts), "7-DoF arm (KUKA-like) of thesis Table 4.1 Arm-Box.")


def simple_models() -> dict[str, str]:
    cube = _link("cube", (0, 0, 0), _box("cube", (1, 1, 1), collide=True, color="0.8 0.3 0.2 1"),
                 1.0, 1 / 6)
    slab = _link("slab", (0, 0, 0), _box("slab", (10, 10, 1), collide=True,
                                         color="0.7 0.7 0.7 0.3"))
    box = _link("box", (0, 0, 0), _box("box", (ARM_BOX,) * 3, collide=True,
                                       color="0.8 0.3 0.2 1"), 1.0, ARM_BOX**2 / 6)
    return {"cube": _model("cube", cube, "Unit cube of the Box-# cases."),
            "slab": _model("slab", slab, "10 x 10 x 1 m slab: ground or wall."),
            "arm_box": _model("arm_box", box, "Box of the Arm-Box case.")}


def standing_poses() -> dict[str, float]:
    """Heights and placements that make the feet and the fingertip touch exactly."""
    quad = 2 * QUAD_LEG * math.cos(QUAD_HIP_PITCH) + FOOT_RADIUS
    human = 0.1 + 2 * HUMANOID_LEG * math.cos(HUMANOID_BEND) + 0.05 + FOOT_RADIUS
    h, l2, l3, tip = ARM_LINKS
    a, b = ARM_POSE[1], ARM_POSE[1] + ARM_POSE[3]
    tip_x = l2 * math.sin(a) + l3 * math.sin(b)
    tip_z = h + l2 * math.cos(a) + l3 * math.cos(b) - tip
    return {"quadruped_trunk_z": quad, "humanoid_pelvis_z": human, "arm_box_x": tip_x,
            "arm_base_z": ARM_BOX + FOOT_RADIUS - tip_z}


def main() -> None:
    models = {**simple_models(), "quadruped": quadruped(), "humanoid": humanoid(), "arm": arm()}
    for name, text in models.items():
        (HERE / f"{name}.sdf").write_text(text)
    for key, value in standing_poses().items():
        print(f"{key}: {value!r}")


if __name__ == "__main__":
    main()
