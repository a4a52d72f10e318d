"""Hyper-parameters of the three SLAM phases (names and defaults after the paper and its reference code)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass
class TrackingConfig:
    """Tracking (every frame).

    Args:
        iters: optimisation iterations per frame.
        first_iters: iterations for the first tracked frame: it has no velocity for the constant-velocity
            guess, so it starts a whole frame's motion away (about 2 cm on the synthetic scenes), more than
            ten small steps can cover.
        first_lr_factor: learning-rate multiplier for that frame (on the analytic corner of the tests,
            30 iterations close a 2 cm miss to 6 mm at the plain rates, to 2 mm at five times them).
        rays: N_cam, pixels sampled per iteration.
        lr_rotation: Adam learning rate of the quaternion (reference code, Replica: 1e-3).
        lr_translation: Adam learning rate of the translation in metres (reference code, Replica: 2e-3).
            Adam's first step moves every coordinate by about the learning rate, so larger rates kick a good
            constant-velocity guess centimetres away (measured on the synthetic room: 1e-2 / 5e-3 gave
            8.9 cm ATE over 200 frames, these 4.9 cm).
        border: pixels this close to the image edge are never sampled.
        constant_velocity: start from the paper's constant-velocity pose (else the previous pose).
        odometry: refine that start by point-to-plane ICP of the last keyframe's depth onto this frame's
            (:class:`mute_slam.loops.odometry.DepthOdometry`; beyond the paper). The constant-velocity guess
            carries the last poses' error into the next frame, and tracking's few steps hardly correct it along the
            direction a wall leaves free, so the error grows; a measured motion carries none of it. Room, seeds
            0-3: ATE 1.45 -> 0.85 cm; TUM 0.72 -> 0.58; 7-Scenes 3.16 -> 3.77 (``suites/odometry.yaml``).
        odometry_colour: with ``odometry``, the colour term's share of the ICP's squared residuals (0 = depth
            alone; Open3D's hybrid RGB-D odometry uses 0.032): it pins down the sideways motion a wall-filling
            view leaves free to depth alone (:class:`mute_slam.place.registration.Photometric`).
        observed_voxel: draw tracking's rays only from pixels whose measured surface point (at the initial pose)
            lies in a cell of this size, in metres, that holds a stored depth point of some keyframe, when at
            least 30 % of the pixels do (:class:`mute_slam.loops.observed_space.ObservedSpace`; beyond the
            paper); 0 draws from every pixel, as the paper. Rays into space no keyframe saw meet a map that has
            not learned it and pull the pose back toward the last keyframes' view (0.05 in the synthetic,
            Replica, TUM and 7-Scenes configs; ``suites/observed_rays.yaml``, ``suites/replica_tracking.yaml``).
        lr_decay: the learning rates decay exponentially to this fraction by the last iteration (1 = off).
        outlier_factor: rays whose depth error exceeds this many times the median are left out (reference
            code: 20; 0 = keep all).
        stop_below: stop early once an iteration moves the pose by less than this (translation in metres
            and quaternion components, whichever is larger); 0 = always run ``iters``. Measured with
            ``benchmarks/frame_time.py`` (2 threads): synthetic room 40 frames 1.29 -> 1.08 s/frame, over
            200 frames ATE 1.73 -> 1.53 cm (one thread); TUM fr1/xyz 37 frames 2.78 -> 1.87 s/frame, ATE
            0.93 -> 0.99 cm; 6e-4 is faster still (TUM 1.60 s/frame) but 1.07 cm.
        n_stratified: free-space samples per ray for tracking (N_g); None = the renderer's. Mapping keeps the
            renderer's: the map must learn free space, while the pose gradient comes from the samples near
            the surface. Measured (``suites/tracking_samples.yaml``, two seeds): synthetic room 200 frames ATE
            1.46 cm with 32, 1.44 with 16, 1.86 with 8; TUM fr1/xyz 1.26 / 1.06 / 1.21 cm; tracking time
            falls about in proportion to the samples.
        lost_factor: warn that tracking may be lost when a frame's loss exceeds this many times the median of
            the 20 frames before (0 = never; see :class:`mute_slam.loops.tracking_watch.TrackingWatch`).
        ground_truth_poses: take every frame's ground-truth pose instead of tracking it, and keep poses fixed in
            mapping and BA: the map's own error, without the trajectory's (the peers' "mapping with
            ground-truth poses"; needs a data set with poses).
    """

    iters: int = 10
    first_iters: int = 30
    first_lr_factor: float = 5.0
    rays: int = 1000
    lr_rotation: float = 1e-3
    lr_translation: float = 2e-3
    lr_decay: float = 0.1
    border: int = 20
    constant_velocity: bool = True
    odometry: bool = False
    odometry_colour: float = 0.0
    observed_voxel: float = 0.0
    outlier_factor: float = 20.0
    stop_below: float = 3e-4
    n_stratified: int | None = None
    lost_factor: float = 8.0
    ground_truth_poses: bool = False


@dataclass
class MappingConfig:
    """Mapping (every ``every`` frames, and when a sub-map was created).

    Args:
        every: K, map every K-th frame.
        iters: iterations per mapping run.
        rays: N_map, rays per iteration over the whole window.
        window: M, co-visible keyframes joining the current frame.
        first_iters: iterations of the first frame's initialisation.
        first_lr_factor: learning-rate multiplier during the initialisation.
        first_color_iters: iterations of the initialisation that query colour at every sample where the renderer's
            ``color_min_weight`` would skip the low-weight ones (None: all of them). The untrained map's TSDF is
            saturated, so the colour loss's pull on it through those samples is not small at first
            (:meth:`~mute_slam.map.scene.Scene.color_everywhere`); once the surface has formed it is. 20 takes the
            TUM sample's first frame from 11.2 to 7.8 s, but whole runs were no faster side by side and the room's
            ATE and mesh got worse (``suites/first_color.yaml``), so every config keeps None.
        new_submap_iters: iterations of the mapping run on the frame that created a sub-map (None: ``iters``).
            The new sub-map's tables start empty, and tracking the next frames against a half-fitted region
            drags the pose (the noise-off room: after sub-map 2 was made at frame 85, tracking moved each pose
            0.8 mm sideways from odometry's start on average, 1.5 cm drift over frames 85-110).
        lr_decoder: Adam learning rate of the decoders (and beta).
        lr_tables: Adam learning rate of the hash tables.
        lr_pose: Adam learning rate of the window's poses (and of global BA's; reference code: 1e-3). Adam's
            step is about the learning rate whatever the gradient, so it sets how far every joint
            optimisation jostles poses that are already good; the synthetic configs use 2e-4.
        optimise_poses: jointly refine the window's poses (the oldest window frame stays fixed).
        optimise_current: with ``optimise_poses``, refine the current frame's pose too (the paper; Co-SLAM's
            ``optim_cur``). The map has not yet fitted what the frame newly sees, so its pose is pulled toward
            the part of the view the map already holds (the room, turning 0.9 degrees a frame: keyframes 5-15
            ended 0.26-0.37 degrees behind in yaw, their neighbours 0.01-0.08). Off, the frame keeps its tracked
            pose until a later window refines it as a keyframe. Alone that measured mixed (better with exact
            depth, worse with sensor noise; ``suites/current_pose.yaml``); with ``tracking.observed_voxel`` it is
            better either way (``suites/observed_rays.yaml``), so the synthetic, Replica and TUM configs turn it off.
        current_frame_share: fraction of the rays drawn from the current frame (the rest split over the
            keyframes); the paper leaves the split open, and an even split starves newly seen regions.
        n_stratified: free-space samples per ray in mapping and global BA (N_g); None = the renderer's. Fewer
            are faster but cost accuracy (``suites/mapping_samples.yaml``, two seeds: room ATE 1.44 cm with
            32, 1.93 with 24, 1.75 with 16; Depth L1 5.4 -> 6.0-6.1 cm), so the configs keep 32.
        ray_end: which rays mapping and BA keep: ``far``, those whose far bound lies in a sub-map (the paper's
            mapping section; tracking always does this), ``band``, those whose TSDF band does (the measured depth
            plus the truncation), or ``surface``, those whose measured surface point does.
            ``far`` never trains a wall within 0.2 x its depth of a box's face with no sub-map beyond (Replica
            layout room, l = 1 m: Depth L1 16.7 -> 6.6 cm with ``surface`` on one run), but ``surface`` tracked
            worse on the synthetic apartment (300 frames, one seed: 2.25 -> 3.05 cm) and on the Replica-layout
            room (2 threads, seeds 0 / 1: 1.63 / 2.94 -> 6.35 / 2.38 cm), and ``band`` too (2.40 / 3.41 -> 3.99 /
            2.69 cm), so every config keeps ``far``; allocation over the far bounds (``submaps.depth_factor``)
            closes those holes instead (docs/measurements.md, "The ray filter", "Holes at sub-map faces").
        sparse_tables: the hash tables get row-sparse gradients and Adam updates only the rows a batch touched
            (lazy Adam: an untouched row keeps its value, where dense Adam moves it on its momentum); it saves
            the zero fill and the whole-table Adam pass, but a batch touches 16-45 % of a table's rows and the
            sparse kernel costs more than they do: no faster on the demo, TUM, 7-Scenes or the late apartment
            (docs/measurements.md, "Row-sparse table gradients"), so it is off. Compiled CPU kernel only.
    """

    every: int = 5
    iters: int = 10
    rays: int = 2000
    window: int = 20
    first_iters: int = 100
    first_lr_factor: float = 5.0
    first_color_iters: int | None = None
    new_submap_iters: int | None = None
    lr_decoder: float = 1e-3
    lr_tables: float = 5e-3
    lr_pose: float = 1e-3
    optimise_poses: bool = True
    optimise_current: bool = True
    current_frame_share: float = 0.5
    n_stratified: int | None = None
    ray_end: Literal["far", "band", "surface"] = "far"
    sparse_tables: bool = False


@dataclass
class BundleAdjustmentConfig:
    """Global bundle adjustment (every ``every`` frames once ``min_keyframes`` exist).

    Args:
        enabled: run global BA at all (the "w/o global BA" ablation turns it off).
        every: run every this many frames (paper: 20).
        min_keyframes: keyframes needed before the first BA.
        keyframes: G, keyframes sampled from the whole database.
        iters: iterations per BA.
        rays: rays per iteration over all sampled keyframes.
    """

    enabled: bool = True
    every: int = 20
    min_keyframes: int = 8
    keyframes: int = 40
    iters: int = 10
    rays: int = 4000


@dataclass
class RelocalisationConfig:
    """Relocalisation when tracking has lost the camera (beyond the paper): the keyframes whose thumbnail
    looks most like the frame are verified by RGB-D registration, tracking is run again from each verified
    pose, and the best is kept if its loss is back to normal (see :mod:`mute_slam.place`).

    Args:
        enabled: describe keyframes (ORB key points, a thumbnail) and relocalise lost frames.
        candidates: keyframes verified per lost frame.
        min_inliers: PnP inliers a verified candidate needs.
        features: ORB key points per keyframe.
    """

    enabled: bool = True
    candidates: int = 5
    min_inliers: int = 25
    features: int = 1000


@dataclass
class LoopClosureConfig:
    """Loop closure (beyond the paper): each new keyframe is registered against the older keyframes that look
    like it; a verified loop whose relative pose disagrees with the estimate corrects the keyframe poses by a
    pose graph, moves every sub-map rigidly with its anchor keyframe and settles the map with a short BA
    (see :class:`mute_slam.loops.loop_closure.LoopCloser`). Needs the place features relocalisation keeps.

    Args:
        enabled: look for loops at every keyframe.
        min_gap: frames at least between a keyframe and its loop match.
        candidates: older keyframes verified per keyframe, most similar thumbnails first.
        min_similarity: thumbnail correlation a candidate needs to be verified at all.
        nearby: older keyframes nearest to the estimated pose verified as well (0: thumbnails only); on the
            synthetic room's loop the thumbnails rank the true revisit (23 deg of heading apart) below fourth.
        nearby_distance, nearby_angle: how near (m, degrees of rotation) such a keyframe must be.
        min_inliers: PnP inliers a loop needs (stricter than relocalisation: a false loop bends the map).
        max_icp_rmse: point-to-plane residual in metres a loop may keep after refinement.
        min_overlap: share of the keyframe's stored depth points the last ICP step must associate with the
            frame's depth. On 7-Scenes redkitchen, views 50 degrees apart gave PnP 54-137 inliers but poses
            10-23 cm off the ground truth, with 26-30 % overlap; right registrations had 57 % (synthetic room)
            and 80 % or more (7-Scenes, 6-13 cm apart).
        consistency, consistency_angle: how closely (m, degrees) the corrections of the estimate that two
            consecutive keyframes' registrations imply must agree for their edges to be confirmed. Room loop
            (one thread): the two registrations of the return to the start, each 2-3 mm from the truth,
            implied corrections 1.6 cm apart (tracking snaps back onto the old map as it returns, so the drift
            changes between keyframes); 7-Scenes: registrations 50 degrees apart, 3.9 cm apart.
        close_above: translation gap in metres above which a loop is closed; smaller gaps only keep the edge
            (its keyframes already agree).
        max_translation_gap, max_rotation_gap: gaps (m, degrees) too large for drift: the match is rejected.
        settle_iters: iterations of the map-only BA over all keyframes after a closure.
    """

    enabled: bool = True
    min_gap: int = 100
    candidates: int = 3
    min_similarity: float = 0.3
    nearby: int = 2
    nearby_distance: float = 1.0
    nearby_angle: float = 45.0
    min_inliers: int = 50
    max_icp_rmse: float = 0.02
    min_overlap: float = 0.4
    consistency: float = 0.025
    consistency_angle: float = 1.5
    close_above: float = 0.02
    max_translation_gap: float = 0.5
    max_rotation_gap: float = 20.0
    settle_iters: int = 20


@dataclass
class ConcurrencyConfig:
    """Tracking beside mapping (paper: mapping runs in its own thread while tracking goes on).

    Args:
        enabled: run allocation, mapping, keyframing and BA on a worker thread; each frame is tracked
            against the map as it is at that moment. Off: the phases run one after the other, bit-reproducibly
            for a given thread count.
        max_lag: frames the worker may fall behind before tracking waits for it.
    """

    enabled: bool = False
    max_lag: int = 2
