"""Off-screen camera rendering with pyrender on the CPU (EGL + Mesa llvmpipe).

Speed comes from splitting the scene. The static environment (tiled floor,
walls, props, their shading and shadows) is rendered **once** per camera with
directional shadows. Each frame then renders only the people, the luggage and
the props that can occlude them, and composites that over the static image by
depth: a pixel whose per-frame depth equals the static depth belongs to an
occluding prop and keeps the static colour. People's shadows are cast onto the
floor by projecting every convex body part along the light direction (planar
shadows), blurred for a soft penumbra. Sensor noise (Gaussian, from the
simulation's sensor generator) and JPEG compression finish the frame.

A second, segmentation pass gives exact instance masks: pixel value = object
id (0 = background); a carried bag takes its carrier's id.

Image conventions: (H, W, 3) uint8 RGB, row 0 at the top.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from contracts.errors import VigilError
from sim.camera import PinholeCamera
from sim.environment import static_boxes
from sim.geometry import box_mesh, part_mesh, tiled_floor_mesh
from sim.look import Drift, Jitter, shift_image, sun_level
from sim.simulate import Simulation, TickState

_RENDER_HINT = (
    "off-screen rendering needs EGL with Mesa: on Debian/Ubuntu run "
    "'apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libgles2' "
    "(the README's setup does this), or pass --no-render for truth only"
)


def import_pyrender() -> Any:
    """Import pyrender for headless EGL rendering, with a helpful error if it cannot work."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    # One llvmpipe raster thread per renderer: the per-frame pass is small, so extra
    # threads cost more than they give, and parallel render processes (--workers) would
    # otherwise oversubscribe the cores. Set LP_NUM_THREADS yourself to override.
    os.environ.setdefault("LP_NUM_THREADS", "1")
    try:
        import pyrender
    except ImportError as exc:  # pragma: no cover - depends on the machine
        raise VigilError(f"cannot import pyrender ({exc}); {_RENDER_HINT}") from None
    except Exception as exc:  # pragma: no cover - e.g. missing libEGL raises at import
        raise VigilError(f"cannot load the OpenGL/EGL libraries ({exc}); {_RENDER_HINT}") from None
    return pyrender


@dataclass
class RenderedFrame:
    """One camera frame: the image and its exact instance mask."""

    rgb: np.ndarray  # (H, W, 3) uint8, after noise (before JPEG)
    mask: np.ndarray  # (H, W) uint16 object ids, 0 = background
    #: the per-frame pass drew meshes (False: nothing dynamic in view, the frame is the
    #: static image and the camera's tail); renderers without a first-draw state say True
    drawn: bool = True


#: off-screen renderers alive in this process (see :meth:`CameraRenderer.close`)
_LIVE_RENDERERS = 0


class CameraRenderer:
    """Renders one camera of a simulation.

    Args:
        cam: calibrated camera.
        sim: the simulation (geometry, appearances, lighting, sensor generator).
        noise_sigma: Gaussian sensor noise, grey levels (0 disables it).
        noise_seed: seed of the noise; frame ``k`` draws its noise from (noise_seed, k), so
            frames do not depend on which process renders them or in which order.
    """

    def __init__(
        self,
        cam: PinholeCamera,
        sim: Simulation,
        noise_sigma: float = 2.5,
        noise_seed: int = 0,
    ):
        self.pyrender = pr = import_pyrender()
        self.cam = cam
        self.sim = sim
        spec = sim.spec
        light = spec.lighting
        self.light_dir = np.asarray(light.direction, dtype=float)
        self.light_dir /= np.linalg.norm(self.light_dir)
        self.shadow_strength = light.shadow_strength
        self.shadow_blur = light.shadow_blur_px
        W, H = cam.width, cam.height
        try:
            self.renderer = pr.OffscreenRenderer(W, H)
            global _LIVE_RENDERERS
            _LIVE_RENDERERS += 1
        except Exception as exc:  # pragma: no cover - depends on the machine
            raise VigilError(
                f"cannot create an off-screen renderer ({exc}); {_RENDER_HINT}"
            ) from None
        # pyrender draws its mesh nodes in an order taken from a set (nondeterministic
        # across processes); a fixed order keeps coincident surfaces' pixels byte-stable
        self.renderer._renderer._sorted_mesh_nodes = _draw_order
        K = cam.K
        # pyrender's IntrinsicsCamera maps pixel-centre coordinates like OpenCV.
        self.pr_cam = pr.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2], K[1, 2], znear=0.2, zfar=200.0)
        cam_pose = cam.opengl_pose()
        light_pose = self._light_pose()
        amb = [light.ambient] * 3

        self._render_static(cam_pose, light_pose, amb)
        self._build_dynamic_scene(cam_pose, light_pose, amb)
        self._make_noise_bank(noise_sigma, noise_seed)
        self._setup_variation()
        self._maps = self._distortion_maps() if cam.has_distortion else None

        # --- per-frame read-back of only the windows people and bags can cover ------------
        # pyrender reads (and linearises) the whole 720x576 colour + depth buffer after
        # every pass, which was about half of a frame's time on llvmpipe. During the
        # per-frame pass its read-back is replaced by _read_windows (see there).
        self._windows: list[tuple[int, int, int, int]] | None = None
        gl_renderer = self.renderer._renderer
        self._pyrender_read = gl_renderer._read_main_framebuffer
        gl_renderer._read_main_framebuffer = self._read_windows

    # -- setup helpers ---------------------------------------------------------------------

    def _render_static(self, cam_pose: np.ndarray, light_pose: np.ndarray, amb: list) -> None:
        """Render the static scene (floor and boxes) once, with shadows: sets ``bg_rgb``
        (H, W, 3) uint8, ``bg_depth`` (H, W) float32 m and ``floor_px``."""
        pr = self.pyrender
        light = self.sim.spec.lighting
        env = self.sim.spec.environment
        f = env.floor
        static = pr.Scene(ambient_light=amb, bg_color=[0.0, 0.0, 0.0, 0.0])
        static.add(
            pr.Mesh.from_trimesh(
                tiled_floor_mesh(f.x_min, f.y_min, f.x_max, f.y_max, f.tile_m, f.colors),
                smooth=False,
            )
        )
        boxes = static_boxes(env)
        glass = [b for b in boxes if b.material == "glass"]
        for b in boxes:
            if b.material == "glass":
                continue  # drawn as an overlay (_render_glass): it hides nothing
            static.add(
                pr.Mesh.from_trimesh(box_mesh(b.size, b.color), smooth=False), pose=b.transform()
            )
        static.add(self.pr_cam, pose=cam_pose)
        static.add(
            pr.DirectionalLight(color=np.ones(3), intensity=light.intensity), pose=light_pose
        )
        color, depth = self.renderer.render(static, flags=pr.RenderFlags.SHADOWS_DIRECTIONAL)
        self.bg_rgb = np.ascontiguousarray(color[:, :, :3])
        self.bg_depth = depth.astype(np.float32)
        self.floor_px = self._floor_pixels()
        self.glass_depth: np.ndarray | None = None
        if glass:
            self._render_glass(glass, cam_pose, light_pose, amb)

    def _render_glass(
        self, glass: list[Any], cam_pose: np.ndarray, light_pose: np.ndarray, amb: list
    ) -> None:
        """The glass overlay: ``glass_depth`` (H, W) float32 m of the nearest pane (0 where
        none is in front of the static scene), ``glass_alpha`` (H, W) float32 its opacity
        (0.22–0.42: a faint tint plus diagonal reflection streaks) and ``glass_rgb``
        (H, W, 3) float32 its colour (the pane's lit tint, brighter in the streaks); the
        static image is blended once here, dynamic pixels behind a pane per frame
        (:meth:`_glass_blend`)."""
        pr = self.pyrender
        light = self.sim.spec.lighting
        scene = pr.Scene(ambient_light=amb, bg_color=[0.0, 0.0, 0.0, 0.0])
        for b in glass:
            scene.add(
                pr.Mesh.from_trimesh(box_mesh(b.size, b.color), smooth=False), pose=b.transform()
            )
        scene.add(self.pr_cam, pose=cam_pose)
        scene.add(pr.DirectionalLight(color=np.ones(3), intensity=light.intensity), pose=light_pose)
        color, depth = self.renderer.render(scene)
        d = depth.astype(np.float32)
        front = (d > 0) & ((self.bg_depth <= 0) | (d < self.bg_depth))
        H, W = d.shape
        v, u = np.mgrid[0:H, 0:W].astype(np.float32)
        streak = 0.5 + 0.5 * np.sin((u + 0.6 * v) / 23.0) * np.sin((u + 0.6 * v) / 61.0)
        self.glass_depth = np.where(front, d, 0.0).astype(np.float32)
        self.glass_alpha = np.where(front, 0.22 + 0.2 * streak, 0.0).astype(np.float32)
        self.glass_rgb = color[:, :, :3].astype(np.float32) * (0.7 + 0.5 * streak)[:, :, None]
        self.bg_rgb = self._glass_blend(self.bg_rgb, front, (0, H, 0, W))

    def _glass_blend(
        self, rgb: np.ndarray, where: np.ndarray, win: tuple[int, int, int, int]
    ) -> np.ndarray:
        """``rgb`` (h, w, 3) uint8 of image window ``win`` seen through the glass at the
        pixels ``where`` (h, w) bool: ``(1 - alpha) · rgb + alpha · glass``."""
        y0, y1, x0, x1 = win
        a = self.glass_alpha[y0:y1, x0:x1][where][:, None]
        g = self.glass_rgb[y0:y1, x0:x1][where]
        out = rgb.copy()
        out[where] = np.clip((1.0 - a) * rgb[where] + a * g + 0.5, 0, 255).astype(np.uint8)
        return out

    def _setup_variation(self) -> None:
        """Light and camera that vary (:mod:`sim.look`): exposure / white-balance drift and
        camera jitter keyed by this camera's noise seed, sunlight patches by the scenario
        seed (the same clouds for every camera)."""
        spec = self.sim.spec
        light = spec.lighting
        self.drift = Drift(light.drift, self.noise_seed) if light.drift is not None else None
        cs = next((c for c in spec.sensors.cameras if c.name == self.cam.name), None)
        amp = cs.jitter_px if cs is not None and cs.jitter_px is not None else None
        if amp is None:
            amp = spec.scene.camera_jitter_px
        self.jitter = Jitter(amp, self.noise_seed) if amp > 0 else None
        self.sun: list[tuple[int, Any, np.ndarray, tuple[int, int, int, int]]] = []
        for k, patch in enumerate(light.sun_patches):
            m = self._sun_mask(patch.area)
            if m is not None:
                self.sun.append((k, patch, *m))

    def _sun_mask(
        self, area: tuple[float, float, float, float]
    ) -> tuple[np.ndarray, tuple[int, int, int, int]] | None:
        """Soft mask (h, w) float32 in [0, 1] of a floor rectangle ``area`` (m) on the
        floor pixels, with its window (y0, y1, x0, x1); None if it is out of view."""
        import cv2

        H, W = self.cam.height, self.cam.width
        x0, y0, x1, y1 = area
        n = 24  # points per edge
        t = np.linspace(0, 1, n)
        edge = np.concatenate(
            [
                np.stack([x0 + (x1 - x0) * t, np.full(n, y0)], 1),
                np.stack([np.full(n, x1), y0 + (y1 - y0) * t], 1),
                np.stack([x1 - (x1 - x0) * t, np.full(n, y1)], 1),
                np.stack([np.full(n, x0), y1 - (y1 - y0) * t], 1),
            ]
        )
        X = np.concatenate([edge, np.zeros((len(edge), 1))], 1)
        uv, front = self.cam.project(X, distort=False)
        if not front.all():
            return None
        mask = np.zeros((H, W), np.uint8)
        cv2.fillPoly(mask, [np.round(uv).astype(np.int32)], 255)
        mask = cv2.GaussianBlur(mask, (15, 15), 0)
        m = (mask.astype(np.float32) / 255.0) * self.floor_px
        ys, xs = np.nonzero(m > 0)
        if not len(ys):
            return None
        win = (int(ys.min()), int(ys.max()) + 1, int(xs.min()), int(xs.max()) + 1)
        return np.ascontiguousarray(m[win[0] : win[1], win[2] : win[3]]), win

    def image_shift(self, frame_index: int) -> tuple[int, int]:
        """Camera-jitter offset ``(dx, dy)`` (px) of frame ``frame_index``: the image, its
        mask and its boxes are all moved by it; (0, 0) without jitter."""
        if self.jitter is None:
            return 0, 0
        return self.jitter.offset(frame_index / self.cam.fps)

    def _build_dynamic_scene(self, cam_pose: np.ndarray, light_pose: np.ndarray, amb: list) -> None:
        """Build the per-frame scene: only people and luggage; static occlusion by depth test.

        People and bags are lit on the CPU (per-vertex Lambert + ambient, matched to the
        static scene's PBR look) and drawn with RenderFlags.FLAT: llvmpipe's PBR fragment
        shader costs about 4x more than the flat one.
        """
        pr = self.pyrender
        sim = self.sim
        light = sim.spec.lighting
        self.shading = _Shading(-self.light_dir, light.ambient, 0.8 * light.intensity / np.pi)
        self.scene = scene = pr.Scene(ambient_light=amb, bg_color=[0.0, 0.0, 0.0, 0.0])
        scene.add(self.pr_cam, pose=cam_pose)
        scene.add(pr.DirectionalLight(color=np.ones(3), intensity=light.intensity), pose=light_pose)
        self.seg_map: dict[Any, Any] = {}
        self.person_meshes: dict[int, _SkinnedMesh] = {}
        self.part_vertices: dict[int, list[np.ndarray]] = {}
        varied = sim.spec.appearance.style == "varied"
        for aid, parts in sim.parts.items():
            meshes = [part_mesh(p, detail=int(varied)) for p in parts]
            if varied and aid in sim.appearance:  # pushed trolleys/pushchairs: no atlas
                sk = _textured_person(pr, sim, aid, parts, meshes, self.shading)
            else:
                sk = _SkinnedMesh(pr, meshes, self.shading)
            sk.node = scene.add(sk.mesh, pose=np.eye(4))
            self.seg_map[sk.node] = _id_color(aid)
            self.person_meshes[aid] = sk
            # shadows and projected boxes use the standard tessellation's hulls (within
            # 0.3 px of the finer varied surface at cam3's distances, 4x fewer vertices)
            coarse = [part_mesh(p) for p in parts] if varied else meshes
            self.part_vertices[aid] = [np.asarray(m.convex_hull.vertices) for m in coarse]
        self.luggage_nodes: dict[int, Any] = {}
        self.luggage_vertices: dict[int, np.ndarray] = {}
        self.luggage_meshes: dict[int, _SkinnedMesh] = {}
        for lid, lt in sim.luggage_type.items():
            tm = box_mesh(lt.size, sim.luggage_color[lid])
            self.luggage_vertices[lid] = np.asarray(tm.vertices)
            flat = tm.copy()
            flat.unmerge_vertices()  # per-face normals: a box is shaded face by face
            sk = _SkinnedMesh(pr, [flat], self.shading, face_normals=True)
            sk.node = scene.add(sk.mesh, pose=np.eye(4))
            self.luggage_meshes[lid] = sk
            self.luggage_nodes[lid] = sk.node

    def _make_noise_bank(self, noise_sigma: float, noise_seed: int) -> None:
        """Sensor noise bank; per-frame choices are keyed by (noise_seed, frame index).

        Kept as its positive and negative parts (``noise_pos``, ``noise_neg``: (4, H, W, 3)
        uint8) so a frame adds it with two saturating OpenCV operations:
        clip(img + n, 0, 255) without int16 temporaries.
        """
        H, W = self.cam.height, self.cam.width
        self.noise_seed = int(noise_seed)
        self.noise_sigma = noise_sigma
        if noise_sigma > 0:
            bank_rng = np.random.default_rng([self.noise_seed, 0xB0A7])
            bank = np.clip(
                np.round(bank_rng.normal(0.0, noise_sigma, (4, H, W, 3))), -127, 127
            ).astype(np.int16)
            self.noise_pos = np.clip(bank, 0, None).astype(np.uint8)
            self.noise_neg = np.clip(-bank, 0, None).astype(np.uint8)

    def _light_pose(self) -> np.ndarray:
        """Pose whose -z axis points along the light direction (pyrender convention)."""
        z = -self.light_dir
        x = np.cross([0.0, 0.0, 1.0], z)
        if np.linalg.norm(x) < 1e-6:
            x = np.array([1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        T = np.eye(4)
        T[:3, :3] = np.stack([x, y, z], axis=1)
        return T

    def _floor_pixels(self) -> np.ndarray:
        """(H, W) bool: the static image shows the floor (z ≈ 0) at this pixel."""
        H, W = self.bg_depth.shape
        v, u = np.mgrid[0:H, 0:W]
        uv = np.stack([u.ravel() + 0.5, v.ravel() + 0.5], axis=1).astype(float)
        ground = self.cam.pixel_to_ground(uv)
        c = self.cam.center
        rng_floor = np.sqrt(((ground - c[:2]) ** 2).sum(1) + c[2] ** 2)
        # depth is along the optical axis: compare the floor point's camera z with it
        X = np.concatenate([ground, np.zeros((len(ground), 1))], axis=1)
        zc = self.cam.world_to_camera(np.nan_to_num(X))[:, 2]
        d = self.bg_depth.ravel()
        ok = np.isfinite(rng_floor) & (d > 0) & (np.abs(zc - d) < 0.05 * np.maximum(d, 1.0))
        return ok.reshape(H, W)

    def _distortion_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """cv2.remap maps: for each distorted output pixel, where to sample the pinhole image."""
        import cv2

        H, W = self.cam.height, self.cam.width
        v, u = np.mgrid[0:H, 0:W].astype(np.float64)
        pts = np.stack([u.ravel(), v.ravel()], axis=1)
        n = cv2.undistortPoints(pts.reshape(-1, 1, 2), self.cam.K, self.cam.dist).reshape(-1, 2)
        K = self.cam.K
        mx = (n[:, 0] * K[0, 0] + K[0, 2]).reshape(H, W).astype(np.float32)
        my = (n[:, 1] * K[1, 1] + K[1, 2]).reshape(H, W).astype(np.float32)
        return mx, my

    # -- per frame ---------------------------------------------------------------------------

    def _off_view(self, state: TickState) -> tuple[set[int], set[int]]:
        """Ids of the people whose body (``in_body``) and whose floor shadow
        (``in_shadow``) certainly fall outside the image, from one projection of every
        person's bounding box (±:data:`BODY_REACH_M` around the root, up to
        :data:`BODY_TOP_M`) and of that box slid along the light onto the floor. Culling
        them changes no pixel: their meshes and shadow polygons would be clipped away.
        A box that reaches behind the camera is never culled."""
        ps = [p for p in state.persons if p.poses is not None]
        if not ps or self._maps is not None:  # distortion moves pixels: cull nothing
            return set(), set()
        r, top = BODY_REACH_M, BODY_TOP_M
        corners = np.array([[dx, dy, z] for dx in (-r, r) for dy in (-r, r) for z in (0.0, top)])
        roots = np.array([[p.x, p.y, 0.0] for p in ps])
        X = (roots[:, None, :] + corners[None]).reshape(-1, 3)
        L = self.light_dir
        G = X - (X[:, 2:3] / L[2]) * L
        G[:, 2] = 0.0
        W, H = self.cam.width, self.cam.height
        out: list[set[int]] = []
        for P in (X, G):
            uv, front = self.cam.project(P, distort=False)
            uv = uv.reshape(len(ps), 8, 2)
            front = front.reshape(len(ps), 8).all(1)
            lo, hi = uv.min(1), uv.max(1)
            m = 4.0  # px: truncating the half-resolution shadow raster never reaches in
            off = front & (
                (hi[:, 0] < -m) | (hi[:, 1] < -m) | (lo[:, 0] > W + m) | (lo[:, 1] > H + m)
            )
            out.append({p.id for p, o in zip(ps, off, strict=True) if o})
        return out[0], out[1]

    def _pose_scene(self, state: TickState) -> None:
        present = {p.id: p for p in state.persons}
        self._culled_body, self._culled_shadow = self._off_view(state)
        for aid, sk in self.person_meshes.items():
            p = present.get(aid)
            sk.mesh.is_visible = p is not None and aid not in self._culled_body
            if sk.mesh.is_visible and p is not None and p.poses is not None:
                sk.update(p.poses)
        lug = {lg.id: lg for lg in state.luggage}
        for lid, node in self.luggage_nodes.items():
            lg = lug.get(lid)
            node.mesh.is_visible = lg is not None
            if lg is not None:
                self.luggage_meshes[lid].update(lg.pose[None])
                carrier = lg.carried_by if lg.carried_by is not None else lid
                self.seg_map[node] = _id_color(carrier)
            else:
                self.seg_map.pop(node, None)

    def _shadow_mask(self, state: TickState) -> tuple[np.ndarray, tuple[int, int, int, int]] | None:
        """Soft planar shadow of people and bags on the floor.

        Returns:
            (mask, (y0, y1, x0, x1)): the shadow darkness in [0, 1] (float32) over the
            full-resolution window where it is non-zero, or None without any shadow.
        """
        import cv2

        H, W = self.cam.height, self.cam.width
        s = 2  # rasterise at half resolution
        mask = np.zeros((H // s, W // s), np.uint8)
        L = self.light_dir
        polys: list[np.ndarray] = []
        culled = getattr(self, "_culled_shadow", set())
        for p in state.persons:
            if p.poses is not None and p.id not in culled:
                polys += [_transform(p.poses[k], v) for k, v in enumerate(self.part_vertices[p.id])]
        for lg in state.luggage:
            polys.append(_transform(lg.pose, self.luggage_vertices[lg.id]))
        if not polys:
            return None
        sizes = [len(P) for P in polys]
        P = np.concatenate(polys)
        ground = P - (P[:, 2:3] / L[2]) * L  # slide each vertex along the light ray to z = 0
        ground[:, 2] = 0.0
        uv, front = self.cam.project(ground, distort=False)
        uv = (uv / s).astype(np.float32)
        start = 0
        for n in sizes:
            if front[start : start + n].all():
                hull = cv2.convexHull(uv[start : start + n]).astype(np.int32)
                cv2.fillConvexPoly(mask, hull, 255)
            start += n
        return self._soft_shadow(mask)

    def _soft_shadow(self, mask: np.ndarray) -> tuple[np.ndarray, tuple[int, int, int, int]] | None:
        """Blur the half-resolution shadow coverage ``mask`` (H/2, W/2) uint8 and return
        it at full resolution, in [0, 1] (float32), over the window where it is
        non-zero (y0, y1, x0, x1); None when it is empty."""
        import cv2

        H, W = self.cam.height, self.cam.width
        s = 2
        if self.shadow_blur > 0:
            k = int(2 * round(self.shadow_blur) + 1)
            mask = cv2.GaussianBlur(mask, (k, k), 0)
        ys, xs = np.nonzero(mask)
        if len(ys) == 0:
            return None
        y0, y1 = max(0, int(ys.min()) - 1) * s, min(H, (int(ys.max()) + 2) * s)
        x0, x1 = max(0, int(xs.min()) - 1) * s, min(W, (int(xs.max()) + 2) * s)
        full = cv2.resize(mask, (W, H), interpolation=cv2.INTER_LINEAR)[y0:y1, x0:x1]
        return full.astype(np.float32) / 255.0, (y0, y1, x0, x1)

    def _dynamic_windows(self) -> list[tuple[int, int, int, int]]:
        """Image windows ``(y0, y1, x0, x1)`` (px, row 0 at the top, ends exclusive) that
        contain every pixel the per-frame pass can draw: the bounding box of each visible
        mesh's projected vertices plus a 2-px margin, clipped to the image; windows that
        overlap or nearly touch are merged. The whole image when a mesh reaches the near
        plane (its projection is then not bounded by its vertices) or was never posed."""
        H, W = self.cam.height, self.cam.width
        R, t, K = self.cam.R, self.cam.t, self.cam.K
        boxes: list[tuple[int, int, int, int]] = []
        for sk in (*self.person_meshes.values(), *self.luggage_meshes.values()):
            if not sk.mesh.is_visible:
                continue
            if sk.positions is None:
                return [(0, H, 0, W)]
            Xc = sk.positions @ R.T + t
            z = Xc[:, 2]
            if z.min() <= 1.01 * self.pr_cam.znear:
                return [(0, H, 0, W)]
            u = K[0, 0] * Xc[:, 0] / z + K[0, 2]
            v = K[1, 1] * Xc[:, 1] / z + K[1, 2]
            x0, x1 = max(0, int(np.floor(u.min())) - 2), min(W, int(np.ceil(u.max())) + 3)
            y0, y1 = max(0, int(np.floor(v.min())) - 2), min(H, int(np.ceil(v.max())) + 3)
            if x1 > x0 and y1 > y0:
                boxes.append((y0, y1, x0, x1))
        return _merge_windows(boxes)

    def _read_windows(self, scene: Any, flags: Any) -> Any:
        """Stand-in for pyrender's ``Renderer._read_main_framebuffer``.

        Outside the per-frame pass it defers to pyrender. During it, it resolves the
        multisampled buffer and reads colour and raw window depth only inside
        ``self._windows``, and returns ``[(window, colour (h, w, 3) uint8, raw depth
        (h, w) float32 in [0, 1], 1 = nothing drawn)]``, rows top-down like pyrender's
        images. Pixels outside the windows are never drawn, so nothing is lost.
        """
        if self._windows is None:
            return self._pyrender_read(scene, flags)
        from OpenGL.GL import (
            GL_COLOR_BUFFER_BIT,
            GL_DEPTH_BUFFER_BIT,
            GL_DEPTH_COMPONENT,
            GL_DRAW_FRAMEBUFFER,
            GL_FLOAT,
            GL_LINEAR,
            GL_NEAREST,
            GL_READ_FRAMEBUFFER,
            GL_RGB,
            GL_UNSIGNED_BYTE,
            glBindFramebuffer,
            glBlitFramebuffer,
            glReadPixels,
        )

        gl = self.renderer._renderer
        H = self.cam.height
        glBindFramebuffer(GL_READ_FRAMEBUFFER, gl._main_fb_ms)
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, gl._main_fb)
        for y0, y1, x0, x1 in self._windows:  # GL rows count from the bottom
            box = (x0, H - y1, x1, H - y0)
            glBlitFramebuffer(*box, *box, GL_COLOR_BUFFER_BIT, GL_LINEAR)
            glBlitFramebuffer(*box, *box, GL_DEPTH_BUFFER_BIT, GL_NEAREST)
        glBindFramebuffer(GL_READ_FRAMEBUFFER, gl._main_fb)
        out = []
        for win in self._windows:
            y0, y1, x0, x1 = win
            h, w = y1 - y0, x1 - x0
            d = glReadPixels(x0, H - y1, w, h, GL_DEPTH_COMPONENT, GL_FLOAT)
            c = glReadPixels(x0, H - y1, w, h, GL_RGB, GL_UNSIGNED_BYTE)
            depth = np.frombuffer(d, dtype=np.float32).reshape(h, w)[::-1]
            color = np.frombuffer(c, dtype=np.uint8).reshape(h, w, 3)[::-1]
            out.append((win, color, depth))
        return out

    def _in_front_raw(self, raw: np.ndarray, win: tuple[int, int, int, int]) -> np.ndarray:
        """:meth:`_in_front` of a window from its raw depth (``_read_windows``), with
        pyrender's own float32 linearisation, so the mask is bit-identical to the
        full-frame test; only drawn pixels are linearised."""
        y0, _, x0, _ = win
        ys, xs = np.nonzero(raw < 1.0)
        zn, zf = self.pr_cam.znear, self.pr_cam.zfar
        d = 2.0 * raw[ys, xs] - 1.0
        z = (2.0 * zn * zf) / (zf + zn - d * (zf - zn))
        bg = self.bg_depth[ys + y0, xs + x0]
        ok = (bg <= 0) | (z < bg - 0.005)
        mask = np.zeros(raw.shape, dtype=bool)
        mask[ys[ok], xs[ok]] = True
        return mask

    def render(
        self, state: TickState, frame_index: int, with_mask: bool = True, warm: bool = False
    ) -> RenderedFrame:
        """Render the scene state ``state`` as camera frame ``frame_index``.

        The first frame this renderer draws anything in uploads the meshes into its GL
        context, and that upload carries the meshes' unshaded vertex colours (every later
        frame writes the shaded ones): a renderer's first drawn frame shows its people and
        bags unshaded. That is the frozen bytes of every dataset's first drawn frame, so
        it stays; but it makes a frame depend on the frames its process drew before.
        ``warm`` says that an earlier frame of this camera was drawn (by this process or
        by another render worker, :class:`sim.camera_job.CameraPool`): meshes then enter
        the context shaded, as in a renderer that drew the earlier frames itself, and the
        frame's bytes no longer depend on which process renders it.
        """

        pr = self.pyrender
        # the skin uploads below are raw GL calls: with several cameras in one process the
        # current context may be another renderer's
        self.renderer._platform.make_current()
        self._pose_scene(state)
        for sk in (*self.person_meshes.values(), *self.luggage_meshes.values()):
            sk.upload(shaded_first=warm)
        windows = self._dynamic_windows()
        layers: list[Any] = []
        if windows:  # nothing dynamic in view: no pass at all
            self._windows = windows
            try:
                layers = self.renderer.render(self.scene, flags=pr.RenderFlags.FLAT)
            finally:
                self._windows = None
        out = self.bg_rgb.copy()
        self._sun(out, frame_index / self.cam.fps)
        self._apply_shadow(out, self._shadow_mask(state) if self.shadow_strength > 0 else None)
        for win, color, raw in layers:
            y0, y1, x0, x1 = win
            dyn = self._in_front_raw(raw, win)
            if self.glass_depth is not None:
                behind = dyn & self._behind_glass(raw, win)
                if behind.any():
                    color = self._glass_blend(color, behind, win)
            np.copyto(out[y0:y1, x0:x1], color, where=dyn[:, :, None])
        mask = np.zeros(out.shape[:2], np.uint16)
        if with_mask and (state.persons or state.luggage) and windows:
            # the segmentation pass draws the same meshes as the colour pass: read back only
            # its windows too (outside them nothing is drawn, so the mask is 0 there either
            # way; bit-identical to the full read-back, checked on 160-person crowds)
            area = sum((y1 - y0) * (x1 - x0) for y0, y1, x0, x1 in windows)
            full = area > 0.6 * out.shape[0] * out.shape[1]  # then one read is cheaper
            self._windows = [(0, out.shape[0], 0, out.shape[1])] if full else windows
            try:
                seg_layers = self.renderer.render(
                    self.scene, flags=pr.RenderFlags.SEG, seg_node_map=self.seg_map
                )
            finally:
                self._windows = None
            for win, seg, raw in seg_layers:
                y0, y1, x0, x1 = win
                ids = seg[:, :, 0].astype(np.uint16) | (seg[:, :, 1].astype(np.uint16) << 8)
                np.copyto(mask[y0:y1, x0:x1], ids, where=self._in_front_raw(raw, win))
        out, mask = self._finish(out, mask, frame_index, with_mask)
        return RenderedFrame(out, mask, drawn=bool(windows))

    def _apply_shadow(
        self, out: np.ndarray, shadow: tuple[np.ndarray, tuple[int, int, int, int]] | None
    ) -> None:
        """Darken the floor pixels of ``out`` (H, W, 3) uint8 in place by a soft shadow
        (:meth:`_soft_shadow`'s result, or None for none)."""
        if shadow is None:
            return
        shade, (y0, y1, x0, x1) = shadow
        shade *= self.floor_px[y0:y1, x0:x1]
        factor = 1.0 - self.shadow_strength * shade
        win = out[y0:y1, x0:x1]
        win[:] = (win.astype(np.float32) * factor[:, :, None]).astype(np.uint8)

    def _sun(self, out: np.ndarray, t: float) -> None:
        """Brighten the sunlight patches of ``out`` (H, W, 3) uint8 in place at time ``t``
        (s)."""
        for k, patch, m, (y0, y1, x0, x1) in self.sun:
            level = sun_level(patch, self.sim.seed, k, t)
            win = out[y0:y1, x0:x1]
            win[:] = np.clip(win * (1.0 + level * m)[:, :, None], 0, 255).astype(np.uint8)

    def _finish(
        self, out: np.ndarray, mask: np.ndarray, frame_index: int, with_mask: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """The camera's tail on a composited frame ``out`` (H, W, 3) uint8 and its
        instance ``mask`` (H, W) uint16: lens distortion, exposure / white-balance drift,
        jitter (image and mask) and sensor noise (image)."""
        import cv2

        t = frame_index / self.cam.fps
        if self._maps is not None:
            out = cv2.remap(out, self._maps[0], self._maps[1], cv2.INTER_LINEAR)
        if self.drift is not None:
            out = cv2.LUT(out, self.drift.lut(t))
        jit = self.image_shift(frame_index)
        if jit != (0, 0):
            out = np.ascontiguousarray(shift_image(out, *jit, fill_edge=True))
        if self.noise_sigma > 0:
            rng = np.random.default_rng([self.noise_seed, int(frame_index)])
            k = int(rng.integers(len(self.noise_pos)))
            W = out.shape[1]
            shift = int(rng.integers(0, W))
            # out + roll(noise, shift, axis=1), saturated: columns [shift, W) take noise
            # columns [0, W - shift), columns [0, shift) take [W - shift, W)
            pos, neg = self.noise_pos[k], self.noise_neg[k]
            for dst, a, b in ((out[:, shift:], 0, W - shift), (out[:, :shift], W - shift, W)):
                if b > a:
                    cv2.add(dst, pos[:, a:b], dst=dst)
                    cv2.subtract(dst, neg[:, a:b], dst=dst)
        if with_mask and mask.any():  # an empty mask stays empty
            if self._maps is not None:
                mask = cv2.remap(mask, self._maps[0], self._maps[1], cv2.INTER_NEAREST)
            if jit != (0, 0):
                mask = shift_image(mask, *jit, fill_edge=False)
        return out, mask

    def _behind_glass(self, raw: np.ndarray, win: tuple[int, int, int, int]) -> np.ndarray:
        """(h, w) bool: the per-frame surface in window ``win`` (raw depth ``raw``) lies
        behind a glass pane (farther than :attr:`glass_depth`)."""
        y0, y1, x0, x1 = win
        gd = self.glass_depth[y0:y1, x0:x1]  # type: ignore[index]
        out = np.zeros(raw.shape, bool)
        ys, xs = np.nonzero((raw < 1.0) & (gd > 0))
        if len(ys):
            zn, zf = self.pr_cam.znear, self.pr_cam.zfar
            d = 2.0 * raw[ys, xs] - 1.0
            z = (2.0 * zn * zf) / (zf + zn - d * (zf - zn))
            out[ys, xs] = z > gd[ys, xs]
        return out

    def _in_front(self, depth: np.ndarray) -> np.ndarray:
        """(H, W) bool: a dynamic surface is drawn here and lies in front of the static scene."""
        return (depth > 0) & ((self.bg_depth <= 0) | (depth < self.bg_depth - 0.005))

    def close(self) -> None:
        """Free the renderer. Every EGL renderer of a process shares one EGL display and
        pyrender terminates it when any renderer is deleted, which breaks the others
        (several cameras in one process): all but the last live renderer destroy only
        their own context."""
        global _LIVE_RENDERERS
        if self.renderer is None:
            return
        _LIVE_RENDERERS -= 1
        plat = getattr(self.renderer, "_platform", None)
        if _LIVE_RENDERERS > 0 and hasattr(plat, "_egl_display"):
            from OpenGL.EGL import eglDestroyContext

            plat.make_current()
            self.renderer._renderer.delete()
            if plat._egl_context is not None:
                eglDestroyContext(plat._egl_display, plat._egl_context)
                plat._egl_context = None
            plat._egl_display = None  # so that no later delete() terminates the display
            self.renderer._renderer = None
            self.renderer._platform = None  # pyrender's __del__ then does nothing
        else:
            self.renderer.delete()
        self.renderer = None


#: half width (m) of the box around a person's root that holds the whole body, arms,
#: own bag and a fallen posture (used only to cull people out of view)
BODY_REACH_M = 1.4
#: height (m) of that box
BODY_TOP_M = 2.5


@dataclass(frozen=True)
class _Shading:
    """Per-vertex lighting: ``albedo * (ambient + diffuse * max(0, n . to_light))``.

    ``to_light`` (3,) unit vector towards the light, world frame.
    """

    to_light: np.ndarray
    ambient: float
    diffuse: float

    def shade(self, albedo: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(V, 3) albedo in [0, 1] and (V, 3) world normals → (V, 3) lit colour."""
        ndl = np.clip(normals @ self.to_light, 0.0, None)
        k = self.ambient + self.diffuse * ndl
        return np.clip(albedo * k[:, None], 0.0, 1.0).astype(np.float32)


class _SkinnedMesh:
    """All rigid parts of one mannequin in a single pyrender mesh (one draw call).

    Part vertices and normals are transformed on the CPU each frame and written
    into the primitive's interleaved vertex buffer (position, normal, colour) in
    place, which is far cheaper in pyrender than one node per part.
    """

    def __init__(
        self,
        pr: Any,
        meshes: list[Any],
        shading: _Shading,
        face_normals: bool = False,
        uv: np.ndarray | None = None,
        texture: Any = None,
    ):
        """``uv`` (V, 2) texture coordinates of the concatenated vertices and ``texture``
        (a pyrender Texture) make a textured mesh: its vertex colours are then the
        lighting only and the texture is the albedo."""
        self.shading = shading
        self.uv = None if uv is None else np.asarray(uv, np.float32)
        self.base_v = [np.asarray(m.vertices, np.float64) for m in meshes]
        if face_normals:
            self.base_n = [
                np.repeat(np.asarray(m.face_normals, np.float64), 3, axis=0) for m in meshes
            ]
        else:
            self.base_n = [np.asarray(m.vertex_normals, np.float64) for m in meshes]
        faces, off = [], 0
        for m in meshes:
            faces.append(np.asarray(m.faces) + off)
            off += len(m.vertices)
        colors = np.concatenate([np.asarray(m.visual.vertex_colors) for m in meshes])
        if texture is not None:
            colors = np.full_like(colors, 255)
        self.albedo = colors[:, :3].astype(np.float32) / 255.0
        extra = {} if texture is None else {"baseColorTexture": texture}
        mat = pr.MetallicRoughnessMaterial(
            alphaMode="OPAQUE",
            baseColorFactor=[1.0, 1.0, 1.0, 1.0],
            metallicFactor=0.2,
            roughnessFactor=0.8,
            **extra,
        )
        self.prim = pr.Primitive(
            positions=np.concatenate(self.base_v),
            normals=np.concatenate(self.base_n),
            texcoord_0=self.uv,
            color_0=colors,
            indices=np.concatenate(faces),
            material=mat,
            mode=4,
        )
        self.mesh = pr.Mesh([self.prim], is_visible=False)
        self.node: Any = None
        self._pending: np.ndarray | None = None
        self.positions: np.ndarray | None = None  # (V, 3) world vertices of the last pose

    def update(self, poses: np.ndarray) -> None:
        """Pose the parts: ``poses`` (P, 4, 4) part→world."""
        vs, ns = [], []
        for T, v, n in zip(poses, self.base_v, self.base_n, strict=True):
            R = T[:3, :3]
            vs.append(v @ R.T + T[:3, 3])
            ns.append(n @ R.T)
        n = np.concatenate(ns)
        lit = self.shading.shade(self.albedo, n)
        rgba = np.concatenate([lit, np.ones((len(lit), 1), np.float32)], axis=1)
        if self.uv is None:
            data = np.hstack([np.concatenate(vs), n, rgba])
        else:  # pyrender's interleaved layout: position, normal, texcoord_0, colour
            data = np.hstack([np.concatenate(vs), n, self.uv, rgba])
        self._pending = np.ascontiguousarray(data, dtype=np.float32)
        self.positions = self._pending[:, :3]

    def upload(self, shaded_first: bool = False) -> None:
        """Write the pending vertices into the GL buffer (or into the primitive before its
        first upload); call with the renderer's context current.

        Before the first upload pyrender builds the buffer from the primitive: positions
        and normals are the pending ones, the colours stay the unshaded vertex colours
        unless ``shaded_first`` (then the pending shaded colours, the buffer every later
        upload writes: see :meth:`CameraRenderer.render`'s ``warm``)."""
        if self._pending is None:
            return
        data = self._pending
        self._pending = None
        if self.prim._vaid is None:  # not yet in the GL context: pyrender uploads it
            self.prim.positions = data[:, :3].copy()
            self.prim.normals = data[:, 3:6].copy()
            if shaded_first:
                self.prim.color_0 = data[:, -4:].copy()
            return
        from OpenGL.GL import GL_ARRAY_BUFFER, glBindBuffer, glBufferSubData

        glBindBuffer(GL_ARRAY_BUFFER, self.prim._buffers[0])
        glBufferSubData(GL_ARRAY_BUFFER, 0, data.nbytes, data)
        glBindBuffer(GL_ARRAY_BUFFER, 0)


class _PartMesh:
    """A part mesh re-indexed for texturing: vertices, normals, colours and faces."""

    def __init__(self, vertices: np.ndarray, normals: np.ndarray, colors: np.ndarray, faces):
        self.vertices = vertices
        self.vertex_normals = normals
        self.faces = faces

        class _Visual:
            vertex_colors = colors

        self.visual = _Visual()


def _textured_person(
    pr: Any, sim: Simulation, aid: int, parts: list[Any], meshes: list[Any], shading: _Shading
) -> _SkinnedMesh:
    """The varied look's mannequin: one mesh with cylindrical texture coordinates per part
    (:func:`sim.texture.part_uv`) and the person's procedural atlas
    (:func:`sim.texture.atlas`, drawn from the scenario seed and the person's id)."""
    from OpenGL.GL import GL_LINEAR

    from sim import texture as tx

    rng = np.random.default_rng([sim.seed, aid, 0x7E47])
    img = tx.atlas(sim.appearance[aid], rng)
    remeshed, uvs = [], []
    for part, m in zip(parts, meshes, strict=True):
        idx, uv, faces = tx.part_uv(
            np.asarray(m.vertices), np.asarray(m.faces), tx.band_of(part.name)
        )
        v = np.asarray(m.vertices)[idx]
        n = np.asarray(m.vertex_normals)[idx]
        c = np.asarray(m.visual.vertex_colors)[idx]
        remeshed.append(_PartMesh(v, n, c, faces))
        uvs.append(uv)
    sampler = pr.Sampler(magFilter=GL_LINEAR, minFilter=GL_LINEAR, wrapS=10497, wrapT=33071)
    # GL puts the first row of the image at the top of the texture (v = 1): flip it
    tex = pr.Texture(source=img[::-1].copy(), source_channels="RGB", sampler=sampler)
    return _SkinnedMesh(pr, remeshed, shading, uv=np.concatenate(uvs), texture=tex)


def _draw_order(scene: Any) -> list[Any]:
    """Stand-in for pyrender's ``Renderer._sorted_mesh_nodes``: the mesh nodes of
    ``scene`` in draw order, opaque ones first, each group back to front by the distance
    of the node's origin from the camera, as pyrender sorts them, but with ties kept in
    the order the nodes were added to the scene.

    pyrender sorts ``scene.mesh_nodes``, a set of nodes hashed by their memory address,
    with a stable sort: tied nodes (every person and bag of the per-frame scene sits at
    the identity pose, so all of them tie) are drawn in the set's iteration order, which
    differs from process to process. Where two meshes' fragments have the same 24-bit
    depth at a sample (people walking close together) the one drawn first wins
    (``GL_LESS``), so the frame's bytes depended on the process (pets-s2 seed 4, cam3:
    frames 1544, 1550 and 1554, one or two pixels before JPEG). The scene graph keeps
    insertion order (a networkx graph, dict-ordered): that order breaks the ties."""
    cam_loc = scene.get_pose(scene.main_camera_node)[:3, 3]
    meshes = scene.mesh_nodes
    nodes = [n for n in scene._digraph.nodes if n in meshes]  # insertion order

    def far_first(n: Any) -> float:
        return -np.linalg.norm(scene.get_pose(n)[:3, 3] - cam_loc)

    solid = sorted((n for n in nodes if not n.mesh.is_transparent), key=far_first)
    trans = sorted((n for n in nodes if n.mesh.is_transparent), key=far_first)
    return solid + trans


def _merge_windows(
    boxes: list[tuple[int, int, int, int]], slack_px: int = 4096
) -> list[tuple[int, int, int, int]]:
    """Merge windows ``(y0, y1, x0, x1)`` while the union of two costs at most
    ``slack_px`` more pixels than the two apart (overlapping ones always merge)."""

    def area(b: tuple[int, int, int, int]) -> int:
        return (b[1] - b[0]) * (b[3] - b[2])

    out = list(boxes)
    merged = True
    while merged and len(out) > 1:
        merged = False
        for i in range(len(out)):
            for j in range(i + 1, len(out)):
                a, b = out[i], out[j]
                u = (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))
                overlap = min(a[1], b[1]) > max(a[0], b[0]) and min(a[3], b[3]) > max(a[2], b[2])
                if overlap or area(u) <= area(a) + area(b) + slack_px:
                    out[j] = u
                    del out[i]
                    merged = True
                    break
            if merged:
                break
    return out


def _id_color(object_id: int) -> np.ndarray:
    """Segmentation colour encoding an object id in R (low byte) and G (high byte)."""
    return np.array([object_id & 255, (object_id >> 8) & 255, 0], dtype=float)


def _transform(T: np.ndarray, verts: np.ndarray) -> np.ndarray:
    return verts @ T[:3, :3].T + T[:3, 3]


def encode_jpeg(rgb: np.ndarray, quality: int) -> bytes:
    """JPEG bytes of an RGB image (baseline, 4:2:0 like PETS' MJPEG)."""
    import cv2

    ok, buf = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:  # pragma: no cover
        raise VigilError("JPEG encoding failed")
    return buf.tobytes()


def encode_png(img: np.ndarray) -> bytes:
    import cv2

    ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:  # pragma: no cover
        raise VigilError("PNG encoding failed")
    return buf.tobytes()
