"""SE(3) pose-graph correction: spread a loop's error over the keyframe chain.

Nodes are keyframe poses T_map_kf; an edge (i, j, T_i_j) says how keyframe j was seen from
keyframe i. Solved with scipy's least squares on rotation-vector + translation parameters, the
first node held fixed (it defines the map frame). The Jacobian's sparsity is declared so the cost
grows with the number of edges, not with its square.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import lil_matrix
from scipy.spatial.transform import Rotation


class PoseGraphError(ValueError):
    """The graph cannot be solved as given (bad indices, too few nodes)."""


@dataclass(frozen=True)
class Edge:
    i: int
    j: int
    T_i_j: np.ndarray
    weight: float = 1.0


def _unpack(x: np.ndarray, fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    params = np.vstack((fixed[None, :], x.reshape(-1, 6)))
    return params[:, :3], params[:, 3:]


def optimise_pose_graph(poses: list[np.ndarray], edges: list[Edge],
                        rotation_weight: float = 1.0, max_iterations: int = 50) -> list[np.ndarray]:
    """Return corrected poses; ``poses[0]`` stays exactly where it was."""
    n = len(poses)
    if n < 2 or not edges:
        return [p.copy() for p in poses]
    for e in edges:
        if not (0 <= e.i < n and 0 <= e.j < n) or e.i == e.j:
            raise PoseGraphError(f"edge ({e.i}, {e.j}) does not join two of the {n} nodes")
    stack = np.stack(poses)
    rotvec0 = Rotation.from_matrix(stack[:, :3, :3]).as_rotvec()
    params0 = np.hstack((rotvec0, stack[:, :3, 3]))
    fixed = params0[0]
    ii = np.array([e.i for e in edges])
    jj = np.array([e.j for e in edges])
    w = np.sqrt(np.array([e.weight for e in edges]))[:, None]
    meas = np.stack([e.T_i_j for e in edges])
    R_meas_inv = Rotation.from_matrix(meas[:, :3, :3]).inv()
    t_meas = meas[:, :3, 3]

    def residuals(x: np.ndarray) -> np.ndarray:
        rotvec, t = _unpack(x, fixed)
        R = Rotation.from_rotvec(rotvec)
        Ri, Rj = R[ii], R[jj]
        # Relative estimate inv(T_i) T_j, then its error against the measurement.
        R_rel = Ri.inv() * Rj
        t_rel = Ri.inv().apply(t[jj] - t[ii])
        r_rot = (R_meas_inv * R_rel).as_rotvec()
        r_trans = t_rel - t_meas
        return np.hstack((r_rot * rotation_weight * w, r_trans * w)).ravel()

    sparsity = lil_matrix((6 * len(edges), 6 * (n - 1)), dtype=np.int8)
    for k, (i, j) in enumerate(zip(ii, jj, strict=True)):
        for node in (i, j):
            if node > 0:
                sparsity[6 * k:6 * k + 6, 6 * (node - 1):6 * node] = 1
    result = least_squares(residuals, params0[1:].ravel(), jac_sparsity=sparsity, method="trf",
                           x_scale="jac", max_nfev=max_iterations)
    rotvec, t = _unpack(result.x, fixed)
    R = Rotation.from_rotvec(rotvec).as_matrix()
    out = []
    for k in range(n):
        T = np.eye(4)
        T[:3, :3] = R[k]
        T[:3, 3] = t[k]
        out.append(T)
    out[0] = poses[0].copy()
    return out
