"""A URDF of the vehicle generated from its parameters (ROS-free): what `robot_description`
carries, with the links and fixed joints of /tf_static under the body frame (`maarco_sim.frames`).

URDF has no ellipsoid: the console is drawn as a cylinder of its length and minor radius along body
x, each drive as a cylinder of its radius and length; the sensors as small boxes. Masses and
inertias are the model's (console and drives), for tools that read them.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence

from maarco_sim.frames import DEFAULT_FRAMES, FrameNames, StaticTransform, static_transforms
from maarco_sim.model.params import VehicleParams

ALONG_X = "0 1.5707963267948966 0"  # rpy that turns a URDF cylinder (axis z) onto x
SENSOR_BOX = 0.03  # [m]


def _quoted(value: str) -> str:
    """An XML attribute value, quoted and escaped (html's escape: xml.sax would bring urllib, ssl
    and OpenSSL into sim_node, 5 MB)."""
    return f'"{html.escape(value, quote=True)}"'


def _rpy(q_xyzw: Sequence[float]) -> str:
    """ZYX roll, pitch, yaw of a quaternion (x, y, z, w)."""
    x, y, z, w = q_xyzw
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return f"{roll!r} {pitch!r} {yaw!r}"


def _cylinder(radius: float, length: float, mass: float, rgba: str) -> str:
    ixx = mass * radius**2 / 2
    iyy = mass * (3 * radius**2 + length**2) / 12
    return (
        f'<visual><origin xyz="0 0 0" rpy="{ALONG_X}"/><geometry><cylinder radius="{radius!r}" '
        f'length="{length!r}"/></geometry><material name="m{rgba.replace(" ", "")}"><color rgba="{rgba}"/>'
        f'</material></visual><inertial><mass value="{mass!r}"/><inertia ixx="{ixx!r}" iyy="{iyy!r}" '
        f'izz="{iyy!r}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def robot_description(
    params: VehicleParams, mounts: Mapping[str, Sequence[float]], frames: FrameNames = DEFAULT_FRAMES
) -> str:
    """The URDF (XML text): the body link, and a link with a fixed joint per static transform of
    the body frame."""
    p = params
    links = [f"<link name={_quoted(frames.body)}>{_cylinder(p.b_cc, 2 * p.a_cc, p.m_cc, '0.9 0.6 0.1 1')}</link>"]
    joints = []
    children: list[StaticTransform] = [t for t in static_transforms(p.d_hd, mounts, frames) if t.parent == frames.body]
    for t in children:
        if t.child.startswith("drive_"):
            body = _cylinder(p.r_hd, p.l_hd, p.m_hd, "0.3 0.3 0.35 1")
        elif t.child.endswith("_link"):
            body = (
                f'<visual><geometry><box size="{SENSOR_BOX} {SENSOR_BOX} {SENSOR_BOX}"/></geometry>'
                '<material name="sensor"><color rgba="0.1 0.4 0.9 1"/></material></visual>'
            )
        else:
            body = ""  # a helper frame (base_link_frd)
        links.append(f"<link name={_quoted(t.child)}>{body}</link>")
        xyz = " ".join(repr(v) for v in t.translation)
        origin = f'<origin xyz="{xyz}" rpy="{_rpy(t.rotation_xyzw)}"/>'
        joints.append(
            f'<joint name={_quoted(f"{t.child}_joint")} type="fixed"><parent link={_quoted(t.parent)}/>'
            f"<child link={_quoted(t.child)}/>{origin}</joint>"
        )
    return '<?xml version="1.0"?>\n<robot name="maarco">' + "".join(links + joints) + "</robot>\n"
