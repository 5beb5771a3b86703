"""Validity-weighted trilinear interpolation on a regular grid (the delta paper's eqs. (13) to (17)).

A calibration stores a vector (forces, motor torques) at the vertices of a regular grid, with a
validity flag k_i per vertex (1 where the device reached the vertex). At a point p in the cell with
lower corner i, the eight corner weights are w_i^0 = (1 - |dx_i|/d_x)(1 - |dy_i|/d_y)(1 - |dz_i|/d_z)
(eq. (16)); near the boundary some corners are invalid, and the weights are renormalized over the valid
ones, w_i = w_i^0 k_i / sum(w^0 k) (eq. (17)). The result is exact at the vertices and for any affine
field on a cell with all corners valid.

Outside the grid, or in a cell whose valid corners all carry zero weight, the policy decides:
"clamp" moves p to the nearest point of the grid's box and, if that cell still has no weighted valid
corner, uses the nearest valid vertex; "none" returns no value, so that the caller can fall back (to a
model, say).

A single lookup is a handful of numpy operations on precomputed flat arrays (no scipy call, which
costs about 67 us per point).
"""

from dataclasses import dataclass

import numpy as np

POLICIES = ("clamp", "none")
# The eight corners of a cell, as index offsets, in the order of the weights returned.
CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


@dataclass
class Lookup:
    """One interpolation: the value, and how it was made."""

    value: np.ndarray | None  # (m,), None when outside under policy "none"
    weights: np.ndarray  # (8,) the renormalized weights w_i of eq. (17), zeros for invalid corners
    vertices: np.ndarray  # (8, 3) int, the corners' grid indices
    valid: np.ndarray  # (8,) bool, k_i of the corners
    inside: bool  # p lay inside the grid's box


class GridInterpolator:
    """values (nx, ny, nz, m) at origin + spacing * index, valid (nx, ny, nz) bool."""

    def __init__(self, origin, spacing, values, valid, policy: str = "clamp"):
        self.origin = np.asarray(origin, dtype=float).reshape(3)
        self.spacing = np.broadcast_to(np.asarray(spacing, dtype=float), (3,)).copy()
        values = np.asarray(values, dtype=float)
        valid = np.asarray(valid, dtype=bool)
        if values.ndim != 4 or values.shape[:3] != valid.shape:
            raise ValueError(f"values must be (nx, ny, nz, m) and valid (nx, ny, nz); got {values.shape}, {valid.shape}")
        if min(valid.shape) < 2:
            raise ValueError(f"a grid needs at least 2 vertices along each axis, got shape {valid.shape}")
        if not np.all(self.spacing > 0):
            raise ValueError(f"spacing must be positive, got {self.spacing}")
        if policy not in POLICIES:
            raise ValueError(f"policy must be one of {POLICIES}, got {policy!r}")
        if not valid.any():
            raise ValueError("the grid has no valid vertex")
        if not np.all(np.isfinite(values[valid])):
            raise ValueError("valid vertices must carry finite values")
        self.shape = np.array(valid.shape)
        self.policy = policy
        self._values = np.where(valid[..., None], values, 0.0).reshape(-1, values.shape[3])
        self._valid = valid.reshape(-1).astype(float)
        self._strides = np.array([valid.shape[1] * valid.shape[2], valid.shape[2], 1])
        self._corner_offsets = CORNERS @ self._strides
        self._valid_points = self.origin + self.spacing * np.argwhere(valid)
        self._valid_flat = np.flatnonzero(valid.reshape(-1))
        self._upper = self.origin + self.spacing * (self.shape - 1)
        # Plain floats for the scalar fast path of __call__.
        self._origin_t, self._spacing_t = tuple(self.origin.tolist()), tuple(self.spacing.tolist())
        self._upper_t = tuple(self._upper.tolist())
        self._last_cell = tuple(int(n) - 2 for n in self.shape)
        self._sx, self._sy = int(self._strides[0]), int(self._strides[1])

    def lookup(self, p) -> Lookup:
        """The interpolated value at p (m) with its weights (see the module docstring)."""
        p = np.asarray(p, dtype=float)
        inside = bool(np.all(p >= self.origin - 1e-12) and np.all(p <= self._upper + 1e-12))
        if not inside and self.policy == "none":
            cell = np.clip(np.floor((p - self.origin) / self.spacing).astype(int), 0, self.shape - 2)
            return Lookup(None, np.zeros(8), cell + CORNERS, np.zeros(8, bool), False)
        q = np.clip(p, self.origin, self._upper)
        s = (q - self.origin) / self.spacing
        cell = np.minimum(np.floor(s).astype(int), self.shape - 2)
        t = s - cell
        # Trilinear weights of the 8 corners, in CORNERS order (eq. (16)).
        wx = np.array([1 - t[0], t[0]])
        wy = np.array([1 - t[1], t[1]])
        wz = np.array([1 - t[2], t[2]])
        w0 = (wx[:, None, None] * wy[None, :, None] * wz[None, None, :]).reshape(8)
        flat = cell @ self._strides + self._corner_offsets
        k = self._valid[flat]
        wk = w0 * k
        total = wk.sum()
        vertices = cell + CORNERS
        if total <= 1e-12:
            if self.policy == "none":
                return Lookup(None, np.zeros(8), vertices, k.astype(bool), inside)
            # No weighted valid corner: the nearest valid vertex (the "nearest valid cell").
            nearest = np.argmin(((self._valid_points - q) ** 2).sum(axis=1))
            return Lookup(self._values[self._valid_flat[nearest]].copy(), np.zeros(8), vertices, k.astype(bool), inside)
        weights = wk / total  # eq. (17)
        return Lookup(weights @ self._values[flat], weights, vertices, k.astype(bool), inside)

    def __call__(self, p) -> np.ndarray | None:
        """The value at p alone: the same numbers as lookup(p).value, on a scalar fast path (1 kHz)."""
        x, y, z = float(p[0]), float(p[1]), float(p[2])
        (ox, oy, oz), (dx, dy, dz), (ux, uy, uz) = self._origin_t, self._spacing_t, self._upper_t
        if not (ox <= x <= ux and oy <= y <= uy and oz <= z <= uz):
            return self.lookup(p).value  # outside: the policy, on the general path
        nx, ny, nz = self._last_cell
        sx, sy, sz = (x - ox) / dx, (y - oy) / dy, (z - oz) / dz
        ix, iy, iz = min(int(sx), nx), min(int(sy), ny), min(int(sz), nz)
        tx, ty, tz = sx - ix, sy - iy, sz - iz
        ux_, uy_, uz_ = 1.0 - tx, 1.0 - ty, 1.0 - tz
        w0 = np.array([ux_ * uy_ * uz_, ux_ * uy_ * tz, ux_ * ty * uz_, ux_ * ty * tz,
                       tx * uy_ * uz_, tx * uy_ * tz, tx * ty * uz_, tx * ty * tz])
        flat = self._corner_offsets + (ix * self._sx + iy * self._sy + iz)
        wk = w0 * self._valid[flat]
        total = wk.sum()
        if total <= 1e-12:
            return self.lookup(p).value
        return (wk @ self._values[flat]) / total

    def values_at(self, points) -> list:
        """[self(p) for p in points], the points (N, 3) m of the grid's box computed together: the same
        operations as __call__'s, on columns (its weights' sum in numpy's order for eight terms, each point's
        weighted sum by matmul of its own 8 weights and 8 rows), the others one at a time through __call__."""
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        results: list = [None] * len(P)
        s = (P - self.origin) / self.spacing
        inside = np.all((P >= self.origin) & (P <= self._upper), axis=1)
        if inside.any():
            index = np.minimum(s[inside].astype(int), self.shape - 2)
            t = s[inside] - index
            u = 1.0 - t
            (tx, ty, tz), (ux, uy, uz) = t.T, u.T
            w0 = np.column_stack([ux * uy * uz, ux * uy * tz, ux * ty * uz, ux * ty * tz,
                                  tx * uy * uz, tx * uy * tz, tx * ty * uz, tx * ty * tz])
            flat = self._corner_offsets + (index @ self._strides)[:, None]
            wk = w0 * self._valid[flat]
            total = ((wk[:, 0] + wk[:, 1]) + (wk[:, 2] + wk[:, 3])) + ((wk[:, 4] + wk[:, 5]) + (wk[:, 6] + wk[:, 7]))
            with np.errstate(divide="ignore", invalid="ignore"):  # rows without weight: __call__'s fallback
                values = (wk[:, None, :] @ self._values[flat])[:, 0, :] / total[:, None]
            for row, point, weight_sum, value in zip(np.flatnonzero(inside), P[inside], total, values):
                results[row] = value if weight_sum > 1e-12 else self(point)
        for row in np.flatnonzero(~inside):
            results[row] = self(P[row])
        return results
