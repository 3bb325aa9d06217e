"""Vectorised rotation helpers. Quaternions are **wxyz**, unit length, and every function
broadcasts over leading dimensions.

Array-API generic: each function works in the namespace of its inputs (numpy on the CPU backend,
torch on the MuJoCo Warp backend; see :mod:`kfa.xp`), keeping their dtype and device.
"""

from __future__ import annotations

from typing import Any

from kfa.xp import asarray_like, namespace

Array = Any  # numpy.ndarray or an array-API array (torch.Tensor)


def quat_normalize(q: Array) -> Array:
    xp = namespace(q)
    return q / xp.linalg.vector_norm(q, axis=-1, keepdims=True)


def quat_conj(q: Array) -> Array:
    xp = namespace(q)
    return xp.concat([q[..., :1], -q[..., 1:]], axis=-1)


def quat_mul(a: Array, b: Array) -> Array:
    """Hamilton product a ⊗ b (apply b first, then a)."""
    xp = namespace(a, b)
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return xp.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _cross(a: Array, b: Array) -> Array:
    xp = namespace(a, b)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return xp.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def quat_apply(q: Array, v: Array) -> Array:
    """Rotate vectors v by q (frame of q → parent frame). ``v`` may be a numpy constant when ``q``
    is another array type: it is moved to q's namespace and device."""
    if namespace(v) is not namespace(q):
        v = asarray_like(v, q)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * _cross(u, v)
    return v + w * t + _cross(u, t)


def quat_apply_inv(q: Array, v: Array) -> Array:
    """Rotate vectors v by q⁻¹ (parent frame → frame of q)."""
    return quat_apply(quat_conj(q), v)


def quat_to_mat(q: Array) -> Array:
    xp = namespace(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = xp.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ],
        axis=-1,
    )
    return xp.reshape(m, tuple(q.shape[:-1]) + (3, 3))


def mat_first_two_columns(q: Array) -> Array:
    """The 6-d orientation encoding: first two columns of R(q), flattened row by row."""
    xp = namespace(q)
    return xp.reshape(quat_to_mat(q)[..., :, :2], tuple(q.shape[:-1]) + (6,))


def quat_to_axis_angle(q: Array) -> Array:
    """Rotation vector (axis · angle, rad) of q, taking the short way round."""
    xp = namespace(q)
    q = xp.where(q[..., :1] < 0, -q, q)
    s = xp.linalg.vector_norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2.0 * xp.atan2(s, q[..., :1])
    scale = xp.where(s > 1e-9, angle / xp.clip(s, min=1e-12), 2.0)
    return q[..., 1:] * scale


def quat_angle(a: Array, b: Array) -> Array:
    """Geodesic angle (rad, in [0, π]) between orientations a and b."""
    xp = namespace(a, b)
    dot = xp.abs(xp.sum(a * b, axis=-1))
    return 2.0 * xp.acos(xp.clip(dot, min=0.0, max=1.0))


def yaw_quat(q: Array) -> Array:
    """Heading-only part of q (rotation about world z)."""
    xp = namespace(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    yaw = xp.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    zero = xp.zeros_like(yaw)
    return xp.stack([xp.cos(yaw / 2), zero, zero, xp.sin(yaw / 2)], axis=-1)


def quat_from_euler_xyz(roll: Array, pitch: Array, yaw: Array) -> Array:
    """Quaternion of R = Rz(yaw)·Ry(pitch)·Rx(roll)."""
    xp = namespace(roll, pitch, yaw)
    cr, sr = xp.cos(roll / 2), xp.sin(roll / 2)
    cp, sp = xp.cos(pitch / 2), xp.sin(pitch / 2)
    cy, sy = xp.cos(yaw / 2), xp.sin(yaw / 2)
    return xp.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


def axis_angle_to_quat(v: Array) -> Array:
    xp = namespace(v)
    angle = xp.linalg.vector_norm(v, axis=-1, keepdims=True)
    half = angle / 2
    axis = xp.where(angle > 1e-12, v / xp.clip(angle, min=1e-12), 0.0)
    return xp.concat([xp.cos(half), axis * xp.sin(half)], axis=-1)


def slerp(a: Array, b: Array, t: Array) -> Array:
    """Spherical interpolation from a (t=0) to b (t=1); t broadcasts against a[..., 0]."""
    xp = namespace(a, b)
    t = asarray_like(t, a)[..., None]
    dot = xp.sum(a * b, axis=-1, keepdims=True)
    b = xp.where(dot < 0, -b, b)
    dot = xp.abs(dot)
    theta = xp.acos(xp.clip(dot, min=-1.0, max=1.0))
    sin = xp.sin(theta)
    near = sin < 1e-6
    safe = xp.where(near, 1.0, sin)
    wa = xp.where(near, 1 - t, xp.sin((1 - t) * theta) / safe)
    wb = xp.where(near, t, xp.sin(t * theta) / safe)
    return quat_normalize(wa * a + wb * b)


def angular_velocity_from_quats(q: Array, dt: float) -> Array:
    """World-frame angular velocity (rad/s) from a quaternion sequence along axis 0 (central
    differences inside, one-sided at the ends)."""
    xp = namespace(q)
    if q.shape[0] < 2:
        return xp.zeros_like(q[..., :3])
    fwd = quat_to_axis_angle(quat_mul(q[1:], quat_conj(q[:-1]))) / dt  # ω between t and t+1
    return xp.concat([fwd[:1], 0.5 * (fwd[1:] + fwd[:-1]), fwd[-1:]], axis=0)
