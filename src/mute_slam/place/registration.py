"""RGB-D registration of a frame against a keyframe: ORB matches, PnP in RANSAC on the keyframe's 3-D key
points (OpenCV), then point-to-plane ICP of the keyframe's stored depth pixels onto the frame's depth."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import torch

from mute_slam.place.features import PlaceFeatures
from mute_slam.structures import Camera, Frame


@dataclass
class Registration:
    """Args:
        pose: (4, 4) float32 the query camera in the reference camera's frame (query-to-reference).
        matches: descriptor matches that passed the ratio test.
        inliers: PnP inliers among them (the verification's measure).
        icp_rmse: point-to-plane RMS residual after refinement in metres (nan when not refined).
        icp_points: correspondences in the last refinement step.
    """

    pose: torch.Tensor
    matches: int
    inliers: int
    icp_rmse: float = float("nan")
    icp_points: int = 0


def match(query: PlaceFeatures, reference: PlaceFeatures, ratio: float = 0.85) -> tuple[np.ndarray, np.ndarray]:
    """Indices into ``query`` and ``reference`` key points of the matches passing Lowe's ratio test."""
    if len(query.descriptors) < 2 or len(reference.descriptors) < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    pairs = cv2.BFMatcher(cv2.NORM_HAMMING).knnMatch(query.descriptors.numpy(), reference.descriptors.numpy(), k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < ratio * p[1].distance]
    return np.array([m.queryIdx for m in good], np.int64), np.array([m.trainIdx for m in good], np.int64)


def register(query: PlaceFeatures, query_frame: Frame, reference: PlaceFeatures,
             reference_points: torch.Tensor | None = None, min_inliers: int = 25,
             surfaces: dict | None = None) -> Registration | None:
    """The pose of ``query_frame`` relative to the reference keyframe, or None when fewer than ``min_inliers``
    matches agree on one. ``reference_points``: (N, 3) camera-frame points of the reference's depth, refined
    onto the query's depth by :func:`refine_point_to_plane` (None: PnP alone). ``surfaces``: a dict the caller
    keeps while registering one query frame against several references, so its :func:`depth_surface` is
    computed once (at 640x480 it costs more than PnP and ICP together)."""
    qi, ri = match(query, reference)
    if len(qi) < min_inliers:
        return None
    cv2.setRNGSeed(0)  # RANSAC draws from OpenCV's generator: the same answer for the same frames
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(
        reference.points.numpy()[ri].astype(np.float64), query.uv.numpy()[qi].astype(np.float64),
        query_frame.camera.matrix(), None, iterationsCount=200, reprojectionError=3.0, confidence=0.999)
    if not ok or inliers is None or len(inliers) < min_inliers:
        return None
    query_from_reference = torch.eye(4, dtype=torch.float64)
    query_from_reference[:3, :3] = torch.from_numpy(cv2.Rodrigues(rvec)[0])
    query_from_reference[:3, 3] = torch.from_numpy(tvec.reshape(3))
    result = Registration(torch.eye(4), len(qi), len(inliers))
    if reference_points is not None:
        surfaces = {} if surfaces is None else surfaces
        if "query" not in surfaces:
            surfaces["query"] = depth_surface(query_frame.depth, query_frame.camera)
        query_from_reference, result.icp_rmse, result.icp_points = refine_point_to_plane(
            reference_points, query_from_reference, query_frame.depth, query_frame.camera, surface=surfaces["query"])
    result.pose = torch.linalg.inv(query_from_reference).float()
    return result


def depth_surface(depth: torch.Tensor, camera: Camera) -> tuple[torch.Tensor, torch.Tensor]:
    """(H, W, 3) float32 camera-frame points and unit normals (facing the camera) of a depth image; normals
    are 0 where a pixel or one of its four neighbours has no depth."""
    vertices = camera.pixel_directions().float() * depth.float()[..., None]
    normals = torch.zeros_like(vertices)
    across = vertices[1:-1, 2:] - vertices[1:-1, :-2]
    down = vertices[2:, 1:-1] - vertices[:-2, 1:-1]
    n = torch.linalg.cross(across, down)
    valid = depth > 0
    valid = valid[1:-1, 1:-1] & valid[1:-1, 2:] & valid[1:-1, :-2] & valid[2:, 1:-1] & valid[:-2, 1:-1]
    n = torch.where(valid[..., None], n / n.norm(dim=-1, keepdim=True).clamp_min(1e-12), 0.0)
    n = torch.where(((n * vertices[1:-1, 1:-1]).sum(-1) > 0)[..., None], -n, n)
    normals[1:-1, 1:-1] = n
    return vertices, normals


def _skew_exp(w: torch.Tensor) -> torch.Tensor:
    zero = torch.zeros((), dtype=w.dtype)
    skew = torch.stack([torch.stack([zero, -w[2], w[1]]), torch.stack([w[2], zero, -w[0]]),
                        torch.stack([-w[1], w[0], zero])])
    return torch.linalg.matrix_exp(skew)


@dataclass
class Photometric:
    """The colour term of :func:`refine_point_to_plane` (Steinbruecker et al.'s, as in Open3D's hybrid RGB-D
    odometry): each reference point's intensity should be the query's at the pixel it projects to.

    Args:
        intensities: (N,) the reference points' intensities in [0, 1].
        image: (H, W) the query's intensity, the size of its depth image.
        weight: the colour term's share of the squared residuals (Open3D's 1 - 0.968); intensities are in
            [0, 1] and depths in metres, so a 1 cm depth residual weighs about as much as a 0.06 intensity one.
    """

    intensities: torch.Tensor
    image: torch.Tensor
    weight: float = 0.032

    def gradients(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(H, W) each: d intensity / d u and / d v (Sobel, per pixel)."""
        image = self.image.double().numpy()
        return (torch.from_numpy(cv2.Sobel(image, cv2.CV_64F, 1, 0, ksize=3) / 8),
                torch.from_numpy(cv2.Sobel(image, cv2.CV_64F, 0, 1, ksize=3) / 8))


def intensity(rgb: torch.Tensor) -> torch.Tensor:
    """(H, W) float32 luma (ITU-R BT.601) of an (H, W, 3) colour image in [0, 1]."""
    return rgb.float() @ torch.tensor([0.299, 0.587, 0.114])


def refine_point_to_plane(points: torch.Tensor, query_from_reference: torch.Tensor, depth: torch.Tensor,
                          camera: Camera, iters: int = 15, max_distance: float = 0.05,
                          surface: tuple[torch.Tensor, torch.Tensor] | None = None,
                          tolerance: float = 1e-7, photometric: Photometric | None = None
                          ) -> tuple[torch.Tensor, float, int]:
    """Gauss-Newton point-to-plane ICP with projective association (KinectFusion's): ``points`` (N, 3) in the
    reference camera are moved by ``query_from_reference`` (4, 4), projected into the query's ``depth`` and
    pulled onto the tangent planes there; pairs further apart than ``max_distance`` are left out.
    Returns the refined transform (float64), the RMS residual in metres and the pairs used. ``surface``: the
    depth's :func:`depth_surface`, if already computed; ``tolerance``: stop once a step is this small (radians and
    metres together). ``photometric``: also match the pairs' intensities, which pins down the motions a planar
    view leaves free (a sideways shift along a wall)."""
    vertices, normals = surface if surface is not None else depth_surface(depth, camera)
    transform, source = query_from_reference.double().clone(), points.double()
    if photometric is not None:
        shade, (du, dv) = photometric.intensities.double(), photometric.gradients()
        image, share = photometric.image.double(), photometric.weight
    rmse, used = float("nan"), 0
    for _ in range(iters):
        p = source @ transform[:3, :3].T + transform[:3, 3]
        u_exact, v_exact, z = camera.project(p)
        u, v = u_exact.round().long(), v_exact.round().long()
        inside = ((z > 0) & (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)).nonzero().squeeze(1)
        q, n = vertices[v[inside], u[inside]].double(), normals[v[inside], u[inside]].double()
        keep = (n.abs().sum(-1) > 0) & ((p[inside] - q).norm(dim=-1) < max_distance)
        pair = inside[keep]  # indices into ``points`` of the pairs used
        p, q, n = p[pair], q[keep], n[keep]
        used = int(p.shape[0])
        if used < 6:
            break
        r = ((p - q) * n).sum(-1)
        rmse = float(r.square().mean().sqrt())
        jacobian = torch.cat([torch.linalg.cross(p, n), n], dim=1)  # d r / d (rotation, translation), left
        if photometric is not None:
            jacobian, r = _with_colour(jacobian, r, p, u_exact[pair], v_exact[pair], shade[pair], image, du, dv,
                                       camera, share)
        step = torch.linalg.lstsq(jacobian.T @ jacobian, -(jacobian.T @ r)).solution
        update = torch.eye(4, dtype=torch.float64)
        update[:3, :3], update[:3, 3] = _skew_exp(step[:3]), step[3:]
        transform = update @ transform
        if float(step.norm()) < tolerance:
            break
    return transform, rmse, used


def _with_colour(jacobian, r, p, u, v, shade, image, du, dv, camera: Camera, share: float):
    """The stacked, weighted geometric and intensity rows: the query's intensity (bilinear) at each pair's
    projection less the reference's, and its derivative through the projection."""
    x0 = u.floor().long().clamp(0, camera.width - 2)
    y0 = v.floor().long().clamp(0, camera.height - 2)
    a, b = (u - x0).clamp(0, 1), (v - y0).clamp(0, 1)

    def bilinear(grid):
        return ((1 - a) * (1 - b) * grid[y0, x0] + a * (1 - b) * grid[y0, x0 + 1] + (1 - a) * b * grid[y0 + 1, x0]
                + a * b * grid[y0 + 1, x0 + 1])

    colour = bilinear(image) - shade
    gu, gv = bilinear(du), bilinear(dv)
    x, y, z = p.unbind(-1)
    g = torch.stack([gu * camera.fx / z, gv * camera.fy / z, -(gu * camera.fx * x + gv * camera.fy * y) / z**2], -1)
    rows = torch.cat([torch.linalg.cross(p, g), g], dim=1)
    geometric, photometric = (1 - share) ** 0.5, share**0.5
    return torch.cat([geometric * jacobian, photometric * rows]), torch.cat([geometric * r, photometric * colour])
