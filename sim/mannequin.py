"""Articulated human mannequins: body parts, appearance and the walking gait.

A mannequin is a set of rigid convex parts (ellipsoids, capsules, spheres and
boxes). :func:`pose_parts` returns each part's pose for a given root state,
gait phase and posture. The same part list drives both the trimesh meshes
the renderer draws and the pybullet collision shapes the lasers hit, so the
two views always agree.

Person frame: origin on the floor between the feet, ``x`` forward, ``y`` left,
``z`` up, metres. Poses are (4, 4) homogeneous part→world transforms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scenarios.appearance import Appearance, random_appearance

__all__ = ["Appearance", "PartShape", "body_parts", "pose_parts", "random_appearance"]

#: Stride length (one full gait cycle) as a fraction of body height.
STRIDE_PER_HEIGHT = 0.8


@dataclass(frozen=True)
class PartShape:
    """A convex part in its own frame; the joint (pivot) is at the part origin.

    kind: "ellipsoid" (radii = half extents), "capsule" (radius, length along -z from
    the joint), "sphere" (radius), "box" (half extents).
    """

    name: str
    kind: str
    dims: tuple[float, ...]
    color: tuple[int, int, int]
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # part centre relative to joint


#: hair part of each hair style: half extents and centre offset, both × height/1.75
_HAIR = {
    "short": ((0.1, 0.09, 0.07), (0.0, 0.0, 0.0)),
    "long": ((0.105, 0.095, 0.14), (-0.025, 0.0, -0.06)),
    "bald": ((0.094, 0.084, 0.06), (0.004, 0.0, -0.01)),
    "bun": ((0.085, 0.085, 0.085), (-0.045, 0.0, 0.0)),
}


def body_parts(a: Appearance) -> list[PartShape]:
    """The parts of a mannequin of appearance ``a`` (sizes scale with height and build;
    in the varied style also with shoulders and girth), followed by the parts of its
    accessory (see :data:`ACCESSORY_PARENT`)."""
    H, b = a.height, a.build
    s = H / 1.75
    leg_r, arm_r = 0.068 * s * b, 0.042 * s * b
    thigh, shin = 0.245 * H, 0.235 * H
    upper, fore = 0.17 * H, 0.165 * H
    if a.varied:
        g, sh = a.girth, a.shoulders
        hd, ho = _HAIR[a.hair_style]
        hair = PartShape("hair", "ellipsoid", tuple(s * d for d in hd), a.hair,
                         tuple(s * o for o in ho))  # fmt: skip
        pelvis = (0.12 * s * b * g, 0.175 * s * b, 0.10 * s)
        torso = (0.13 * s * b * g, 0.2 * s * b * sh, 0.19 * s)
    else:
        hair = PartShape("hair", "ellipsoid", (0.1 * s, 0.09 * s, 0.07 * s), a.hair)
        pelvis = (0.12 * s * b, 0.175 * s * b, 0.10 * s)
        torso = (0.13 * s * b, 0.2 * s * b, 0.19 * s)
    return [
        PartShape("pelvis", "ellipsoid", pelvis, a.trousers),
        PartShape("torso", "ellipsoid", torso, a.shirt),
        PartShape("neck", "capsule", (0.05 * s, 0.06 * s), a.skin),
        PartShape("head", "ellipsoid", (0.095 * s, 0.085 * s, 0.115 * s), a.skin),
        hair,
        PartShape("thigh_l", "capsule", (leg_r, thigh), a.trousers),
        PartShape("thigh_r", "capsule", (leg_r, thigh), a.trousers),
        PartShape("shin_l", "capsule", (leg_r * 0.8, shin), a.trousers),
        PartShape("shin_r", "capsule", (leg_r * 0.8, shin), a.trousers),
        PartShape(
            "foot_l", "box", (0.12 * s, 0.045 * s, 0.035 * s), (30, 28, 26), (0.05 * s, 0, 0)
        ),
        PartShape(
            "foot_r", "box", (0.12 * s, 0.045 * s, 0.035 * s), (30, 28, 26), (0.05 * s, 0, 0)
        ),
        PartShape("upper_arm_l", "capsule", (arm_r, upper), a.shirt),
        PartShape("upper_arm_r", "capsule", (arm_r, upper), a.shirt),
        PartShape("forearm_l", "capsule", (arm_r * 0.85, fore), a.skin),
        PartShape("forearm_r", "capsule", (arm_r * 0.85, fore), a.skin),
        *_accessory_parts(a, fore),
    ]


#: the body part (index in :func:`body_parts`) each accessory hangs from: a rucksack on
#: the torso's back, a shoulder bag at the left hip (on the pelvis), a hand bag from the
#: right hand (on the forearm, so it swings with the arm)
ACCESSORY_PARENT = {"rucksack": 1, "shoulder_bag": 0, "handbag": 14}


def _accessory_parts(a: Appearance, fore: float) -> list[PartShape]:
    """The box of ``a``'s own bag in its parent part's frame (none without one)."""
    if a.accessory is None:
        return []
    s, b = a.height / 1.75, a.build
    if a.accessory == "rucksack":
        back = 0.13 * s * b * a.girth
        dims, off = (0.07, 0.15, 0.2), (-(back + 0.06), 0.0, 0.01)
    elif a.accessory == "shoulder_bag":
        side = 0.175 * s * b + 0.035
        dims, off = (0.13, 0.035, 0.11), (0.02, side, 0.02)
    else:  # handbag, below the right hand
        dims, off = (0.12, 0.035, 0.1), (0.0, 0.0, -(fore + 0.1))
    return [PartShape(a.accessory, "box", dims, a.accessory_color, off)]


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_I3 = np.eye(3)
_I3.flags.writeable = False


def _T(R: np.ndarray, p: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    T = np.zeros((4, 4))
    T[:3, :3] = R
    T[:3, 3] = p
    T[3, 3] = 1.0
    return T


def gait_amplitude(speed: float) -> float:
    """Hip swing amplitude (rad) for walking speed ``speed`` (m/s); 0 when standing."""
    return float(np.clip(0.33 * speed / 1.3, 0.0, 0.45))


#: ground speed (m/s) above which the gait turns into a run (blended in over
#: :data:`RUN_BLEND` m/s): longer strides, more knee flex, bent arms, forward lean
RUN_GAIT_SPEED = 2.2
RUN_BLEND = 0.6
#: postures of a fall (see :func:`fall_angle`)
FALL_POSTURES = ("fall", "lie", "get_up")


def run_blend(speed: float) -> float:
    """0 (walking) … 1 (running) for ground speed ``speed`` (m/s)."""
    return float(np.clip((speed - RUN_GAIT_SPEED) / RUN_BLEND, 0.0, 1.0))


def stride_scale(speed: np.ndarray) -> np.ndarray:
    """Stride length relative to the walking stride at ground speeds ``speed`` (m/s):
    exactly 1 up to :data:`RUN_GAIT_SPEED`, then growing as ``(v / RUN_GAIT_SPEED)^0.7``
    (runners lengthen their strides as well as quickening them)."""
    v = np.asarray(speed, dtype=float)
    return np.where(
        v > RUN_GAIT_SPEED, (np.maximum(v, RUN_GAIT_SPEED) / RUN_GAIT_SPEED) ** 0.7, 1.0
    )


def fall_angle(posture: str, progress: float) -> float:
    """Backward tilt (rad, 0 upright … π/2 lying on the back) of a fall posture at
    ``progress`` (0 … 1) of its interval: ``fall`` accelerates down (quadratic),
    ``lie`` is flat, ``get_up`` rises smoothly; 0 for every other posture."""
    p = min(1.0, max(0.0, progress))
    if posture == "fall":
        return math.pi / 2 * p * p
    if posture == "lie":
        return math.pi / 2
    if posture == "get_up":
        return math.pi / 2 * (1.0 - p * p * (3.0 - 2.0 * p))
    return 0.0


def lying_lift(a: Appearance) -> float:
    """Height (m) of the body axis above the floor when lying on the back: the deepest
    part behind it (torso, pelvis, back of the head and hair) then touches the floor."""
    s = a.height / 1.75
    return s * max(0.13 * a.build, 0.12 * a.build, 0.106)


def _leg_poses(
    phase: float,
    amp: float,
    sitting: bool,
    hip_y: float,
    hip_z: float,
    bob: float,
    thigh: float,
    shin: float,
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Root-frame ``(thigh, shin, foot)`` poses (4, 4) of the left then the right leg.

    Args:
        phase: gait phase, rad; amp: swing amplitude, rad (0 when sitting).
        hip_y: lateral hip offset, m; hip_z: hip height, m; bob: vertical bob, m.
        thigh, shin: segment lengths, m.
    """
    legs = []
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        ph = phase + (0.0 if side == "l" else math.pi)
        if sitting:
            hip_a = -math.pi / 2  # thigh forward (rotation about y: -90 deg points -z to +x)
            knee = math.pi / 2
        else:
            hip_a = -amp * math.sin(ph)
            knee = (1.6 * amp) * max(0.0, math.sin(ph + math.pi / 2)) if amp > 0 else 0.0
        hip = np.array([0.0, sgn * hip_y, hip_z + bob])
        R_t = _rot_y(hip_a)
        thigh_T = _T(R_t, hip)
        knee_p = hip + R_t @ np.array([0.0, 0.0, -thigh])
        R_s = _rot_y(hip_a + knee)
        shin_T = _T(R_s, knee_p)
        ankle = knee_p + R_s @ np.array([0.0, 0.0, -shin])
        foot_T = _T(_I3, ankle)
        legs.append((thigh_T, shin_T, foot_T))
    return legs


def _arm_poses(
    phase: float,
    amp: float,
    sitting: bool,
    sh_y: float,
    shoulder_z: float,
    upper: float,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Root-frame ``(upper arm, forearm)`` poses (4, 4) of the left then the right arm.

    Args:
        phase: gait phase, rad; amp: swing amplitude, rad (0 when sitting).
        sh_y: lateral shoulder offset, m; shoulder_z: shoulder height, m.
        upper: upper-arm length, m.
    """
    arms = []
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        ph = phase + (math.pi if side == "l" else 0.0)  # arms swing against the legs
        if sitting:
            sw, elbow = -0.35, -1.1
        else:
            sw = -0.9 * amp * math.sin(ph)
            elbow = -0.25 - 0.5 * amp
        shoulder = np.array([0.0, sgn * sh_y, shoulder_z])
        R_u = _rot_y(sw) @ np.array(
            [
                [1, 0, 0],
                [0, math.cos(0.06), -sgn * math.sin(0.06)],
                [0, sgn * math.sin(0.06), math.cos(0.06)],
            ]
        )
        up_T = _T(R_u, shoulder)
        elbow_p = shoulder + R_u @ np.array([0.0, 0.0, -upper])
        fore_T = _T(R_u @ _rot_y(elbow), elbow_p)
        arms.append((up_T, fore_T))
    return arms


def pose_parts(
    a: Appearance,
    x: float,
    y: float,
    heading: float,
    phase: float,
    speed: float,
    posture: str = "stand",
    seat_height: float = 0.45,
    progress: float = 1.0,
    running: bool = False,
) -> np.ndarray:
    """Part→world poses (P, 4, 4) in the order of :func:`body_parts`: the body's
    (:func:`_body_poses`, which documents the arguments), then an accessory's, which
    moves with its parent part (:data:`ACCESSORY_PARENT`)."""
    poses = _body_poses(a, x, y, heading, phase, speed, posture, seat_height, progress, running)
    if a.accessory is None:
        return poses
    return np.concatenate([poses, poses[ACCESSORY_PARENT[a.accessory]][None]])


def _body_poses(
    a: Appearance,
    x: float,
    y: float,
    heading: float,
    phase: float,
    speed: float,
    posture: str = "stand",
    seat_height: float = 0.45,
    progress: float = 1.0,
    running: bool = False,
) -> np.ndarray:
    """Part→world poses (P, 4, 4) of the body parts (the first 15 of :func:`body_parts`).

    Args:
        a: appearance (sizes).
        x, y: root position on the floor, m (world frame).
        heading: facing direction, rad from world +x.
        phase: gait phase, rad (advances 2π per stride).
        speed: ground speed, m/s (sets the swing amplitude; with ``running``, above
            :data:`RUN_GAIT_SPEED` the gait becomes a run).
        posture: "stand" (walking or standing), "sit", or a fall posture ("fall",
            "lie", "get_up": the standing body tilted backwards by :func:`fall_angle`;
            lying, it rests on its back on the floor with the pelvis above ``(x, y)``
            and the head on the side opposite ``heading``).
        progress: 0 … 1 through a "fall" or "get_up" movement.
        running: the person is running (a ``run`` step), not just moving fast (a
            catch-up or a crowd push keeps the walking gait).
    """
    if posture in FALL_POSTURES:
        return _fallen(a, x, y, heading, fall_angle(posture, progress))
    H, b = a.height, a.build
    s = H / 1.75
    thigh, shin = 0.245 * H, 0.235 * H
    upper = 0.17 * H
    run = run_blend(speed) if running and posture != "sit" else 0.0
    if run > 0:
        return _running(a, x, y, heading, phase, run)
    amp = gait_amplitude(speed) if posture != "sit" else 0.0
    hip_z = thigh + shin + 0.035 * s
    bob = 0.012 * s * abs(math.sin(phase)) * (amp / 0.33) if amp > 0 else 0.0
    sitting = posture == "sit"
    if sitting:
        hip_z = seat_height + 0.06 * s
    root = _T(_rot_z(heading), (x, y, 0.0))
    parts: list[np.ndarray] = []
    pelvis_z = hip_z + 0.03 * s + bob
    torso_z = pelvis_z + 0.25 * s
    shoulder_z = torso_z + 0.14 * s
    pelvis = _T(_I3, (0.0, 0.0, pelvis_z))
    torso = _T(_I3, (0.0 if not sitting else -0.02, 0.0, torso_z))
    neck = _T(_I3, (0.0, 0.0, shoulder_z + 0.08 * s))
    head = _T(_I3, (0.01 * s, 0.0, shoulder_z + 0.2 * s))
    hair = _T(_I3, (-0.005 * s, 0.0, shoulder_z + 0.26 * s))
    parts += [pelvis, torso, neck, head, hair]
    hip_y = 0.09 * s * b
    legs = _leg_poses(phase, amp, sitting, hip_y, hip_z, bob, thigh, shin)
    parts += [legs[0][0], legs[1][0], legs[0][1], legs[1][1], legs[0][2], legs[1][2]]
    sh_y = 0.215 * s * b
    arms = _arm_poses(phase, amp, sitting, sh_y, shoulder_z, upper)
    parts += [arms[0][0], arms[1][0], arms[0][1], arms[1][1]]
    return np.stack([root @ p for p in parts])


#: part indices (order of :func:`body_parts`) of the legs (thighs, shins, feet) and arms
_LEGS = [5, 6, 7, 8, 9, 10]
_ARMS = [11, 12, 13, 14]


def _fallen(a: Appearance, x: float, y: float, heading: float, tilt: float) -> np.ndarray:
    """The upright standing body tilted backwards by ``tilt`` rad about the feet, then
    slid so that at π/2 the pelvis is above the root and the back rests on the floor."""
    upright = _body_poses(a, 0.0, 0.0, 0.0, 0.0, 0.0, "stand")
    s = a.height / 1.75
    pelvis_z = 0.245 * a.height + 0.235 * a.height + 0.065 * s
    st = math.sin(tilt)
    # limbs are thinner than the trunk: lying, they sink onto the floor too (shifted
    # backwards in the upright frame, which the tilt turns into down)
    lift = lying_lift(a)
    upright = upright.copy()
    for idx, radius in ((_LEGS, 0.068 * s * a.build), (_ARMS, 0.042 * s * a.build)):
        upright[idx, 0, 3] -= (lift - radius) * st
    fall = _T(_rot_y(-tilt), (pelvis_z * st, 0.0, lying_lift(a) * st))
    root = _T(_rot_z(heading), (x, y, 0.0))
    return np.einsum("ij,pjk->pik", root @ fall, upright)


def _running(
    a: Appearance, x: float, y: float, heading: float, phase: float, run: float
) -> np.ndarray:
    """A running stride at blend ``run`` (0 … 1): the walking gait at its largest swing
    with more knee flex, a bob, arms bent at the elbow and the upper body leaning
    forward about the hips."""
    H, b = a.height, a.build
    s = H / 1.75
    thigh, shin = 0.245 * H, 0.235 * H
    upper = 0.17 * H
    amp = 0.45 + 0.2 * run
    hip_z = thigh + shin + 0.035 * s
    bob = (0.012 + 0.03 * run) * s * abs(math.sin(phase))
    root = _T(_rot_z(heading), (x, y, 0.0))
    lean = 0.18 * run
    pelvis_z = hip_z + 0.03 * s + bob
    hip = np.array([0.0, 0.0, hip_z + bob])
    # the upper body pivots forward about the hip centre
    up = _T(_rot_y(lean), hip) @ _T(_I3, -hip)
    torso_z = pelvis_z + 0.25 * s
    shoulder_z = torso_z + 0.14 * s
    parts = [
        _T(_I3, (0.0, 0.0, pelvis_z)),
        up @ _T(_I3, (0.0, 0.0, torso_z)),
        up @ _T(_I3, (0.0, 0.0, shoulder_z + 0.08 * s)),
        up @ _T(_I3, (0.01 * s, 0.0, shoulder_z + 0.2 * s)),
        up @ _T(_I3, (-0.005 * s, 0.0, shoulder_z + 0.26 * s)),
    ]
    hip_y = 0.09 * s * b
    legs = []
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        ph = phase + (0.0 if side == "l" else math.pi)
        hip_a = -amp * math.sin(ph)
        knee = (1.6 * amp + 0.9 * run) * max(0.0, math.sin(ph + math.pi / 2))
        h = np.array([0.0, sgn * hip_y, hip_z + bob])
        R_t = _rot_y(hip_a)
        knee_p = h + R_t @ np.array([0.0, 0.0, -thigh])
        R_s = _rot_y(hip_a + knee)
        ankle = knee_p + R_s @ np.array([0.0, 0.0, -shin])
        legs.append((_T(R_t, h), _T(R_s, knee_p), _T(_I3, ankle)))
    parts += [legs[0][0], legs[1][0], legs[0][1], legs[1][1], legs[0][2], legs[1][2]]
    arms = _arm_poses(phase, amp, False, 0.215 * s * b, shoulder_z, upper)
    bent = []
    for side, (up_T, _fore) in zip(("l", "r"), arms, strict=True):
        ph = phase + (math.pi if side == "l" else 0.0)
        R_u = up_T[:3, :3]
        elbow_p = up_T[:3, 3] + R_u @ np.array([0.0, 0.0, -upper])
        elbow = -0.25 - 0.5 * amp - 1.2 * run * (0.8 + 0.2 * math.sin(ph))
        bent.append((up @ up_T, up @ _T(R_u @ _rot_y(elbow), elbow_p)))
    parts += [bent[0][0], bent[1][0], bent[0][1], bent[1][1]]
    return np.stack([root @ p for p in parts])


def hand_position(poses: np.ndarray, a: Appearance, side: str = "r") -> np.ndarray:
    """World position (3,) of a hand (end of the forearm), m."""
    i = 14 if side == "r" else 13
    fore = 0.165 * a.height
    return (poses[i] @ np.array([0.0, 0.0, -fore, 1.0]))[:3]
