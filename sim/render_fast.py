"""The opt-in ``fast`` render profile: every person and bag in one draw call (issue 14).

The default profile (:class:`sim.render.CameraRenderer`) keeps its bytes; this one is
chosen with ``generate(render_profile="fast")`` / ``vigil generate --render-profile fast``
and recorded in the manifest. It shares the default's static image (floor, walls, props,
their shadows, glass), its sunlight, drift, jitter, distortion and sensor noise, and
changes how the per-frame people and bags are drawn:

* **one vertex buffer for everybody**, built once: every body part of every person and
  every bag, in its part frame, with per-vertex albedo, texture coordinates, atlas layer
  and the index of its part's transform. Per frame only the transforms move: a
  (slots, 4, 4) float32 texture of part→world matrices (row 3 carries the object id the
  mask reports, so a carried bag takes its carrier's id) is uploaded, and the vertex
  shader skins, lights (the default's per-vertex Lambert + ambient) and projects. The
  varied look's textured people are left unshaded (texture colour only), because that
  is how the default renders them (measured: its per-vertex lighting does not reach
  the textured meshes; with it the two profiles differ by 4.8 grey levels per pixel,
  without it by 1.1);
* **colour and instance id in the same pass** (two render targets): the mask is exactly
  the pixels the image shows, from the same triangles; no second segmentation pass;
* **static occlusion in the fragment shader**: a fragment behind the static scene's
  depth (less 5 mm, like the default's composite) is discarded, and one behind a glass
  pane is blended with the pane as in the default;
* **planar shadows on the GPU**: the standard-tessellation parts (the default's) are
  flattened along the light onto the floor into a half-resolution coverage buffer (the
  union of a closed part's projected triangles is its shadow), then blurred and applied
  as in the default;
* **no multisampling** (single-sample buffers; edges are aliased).

Frames of the two profiles differ (edges, sub-pixel coverage), so a dataset records
its profile (manifest ``render_profile``, only when not the default) and the benches'
cache keys include it.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from sim.render import CameraRenderer, RenderedFrame
from sim.simulate import TickState

#: the render profiles: ``default`` (byte-stable, pyrender, 4x MSAA) and ``fast``
PROFILES = ("default", "fast")

_VS = """#version 410 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec3 a_col;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in float a_slot;
layout(location = 5) in float a_layer;
uniform sampler2D u_mats;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_to_light;
uniform float u_ambient;
uniform float u_diffuse;
uniform int u_shadow;
out vec3 v_col;
out vec2 v_uv;
out float v_z;
flat out float v_layer;
flat out uint v_id;
void main() {
    int s = int(a_slot + 0.5);
    vec4 r0 = texelFetch(u_mats, ivec2(0, s), 0);
    vec4 r1 = texelFetch(u_mats, ivec2(1, s), 0);
    vec4 r2 = texelFetch(u_mats, ivec2(2, s), 0);
    vec4 r3 = texelFetch(u_mats, ivec2(3, s), 0);
    vec4 p = vec4(a_pos, 1.0);
    vec3 w = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
    if (u_shadow == 1) {
        w = w - (w.z / u_to_light.z) * u_to_light;
        w.z = 0.0;
    }
    vec3 n = vec3(dot(r0.xyz, a_nrm), dot(r1.xyz, a_nrm), dot(r2.xyz, a_nrm));
    float k = u_ambient + u_diffuse * max(dot(n, u_to_light), 0.0);
    v_col = clamp(a_col * k, 0.0, 1.0);
    // textured (varied look) people show their atlas unshaded, as the default draws them
    if (a_layer >= 0.0) v_col = vec3(1.0);
    v_uv = a_uv;
    v_layer = a_layer;
    v_id = uint(r3.x + 0.5);
    vec4 e = u_view * vec4(w, 1.0);
    v_z = -e.z;
    gl_Position = u_proj * e;
}
"""

_FS = """#version 410 core
in vec3 v_col;
in vec2 v_uv;
in float v_z;
flat in float v_layer;
flat in uint v_id;
uniform sampler2D u_bg_depth;
uniform sampler2DArray u_atlas;
uniform sampler2D u_glass_depth;
uniform sampler2D u_glass;
uniform int u_has_glass;
uniform int u_shadow;
layout(location = 0) out vec4 o_col;
layout(location = 1) out uint o_id;
void main() {
    if (u_shadow == 1) {
        o_col = vec4(1.0);
        o_id = 0u;
        return;
    }
    ivec2 px = ivec2(gl_FragCoord.xy);
    float bg = texelFetch(u_bg_depth, px, 0).r;
    if (bg > 0.0 && v_z >= bg - 0.005) discard;
    vec3 c = v_col;
    if (v_layer >= 0.0) c *= texture(u_atlas, vec3(v_uv, v_layer)).rgb;
    if (u_has_glass == 1) {
        float gd = texelFetch(u_glass_depth, px, 0).r;
        if (gd > 0.0 && v_z > gd) {
            vec4 g = texelFetch(u_glass, px, 0);
            c = (1.0 - g.a) * c + g.a * g.rgb;
        }
    }
    o_col = vec4(clamp(c, 0.0, 1.0), 1.0);
    o_id = v_id;
}
"""

#: floats per vertex: position 3, normal 3, albedo 3, uv 2, slot 1, atlas layer 1
_STRIDE = 13


class FastCameraRenderer(CameraRenderer):
    """The ``fast`` profile's renderer (module docstring); same constructor, ``render``,
    ``image_shift``, ``bg_depth``, ``part_vertices`` and ``luggage_vertices`` as
    :class:`sim.render.CameraRenderer`, so box truth and the camera jobs use either."""

    profile = "fast"
    #: people shorter than this on the image (px, 1.8 m at the root's depth) are drawn
    #: with the low-polygon parts (:func:`_low_poly`)
    LOD_PX = 100.0

    # -- set-up ----------------------------------------------------------------------------

    def _build_dynamic_scene(self, cam_pose: np.ndarray, light_pose: np.ndarray, amb: list) -> None:
        """Build the merged vertex buffer, the shaders, the transform texture and the
        framebuffers (the static image is already rendered)."""
        from sim.geometry import box_mesh, part_mesh
        from sim.render import _Shading

        sim = self.sim
        light = sim.spec.lighting
        self.shading = _Shading(-self.light_dir, light.ambient, 0.8 * light.intensity / np.pi)
        varied = sim.spec.appearance.style == "varied"
        chunks: list[np.ndarray] = []
        faces: list[np.ndarray] = []
        n_vert = 0
        slot = 0
        atlases: list[np.ndarray] = []
        # person id → its first transform slot; id (a bag: -1 - id) → index range
        # (first, count) of the full-detail colour pass, of the shadow pass, of the
        # low-polygon colour pass
        self._person_slots: dict[int, int] = {}
        self._draw: dict[int, tuple[int, int]] = {}
        self._shadow_draw: dict[int, tuple[int, int]] = {}
        self._draw_low: dict[int, tuple[int, int]] = {}
        self.part_vertices: dict[int, list[np.ndarray]] = {}
        n_idx = 0
        if varied:
            from sim import texture as tx

        def add(v: np.ndarray, f: np.ndarray) -> tuple[int, int]:
            nonlocal n_vert, n_idx
            chunks.append(v)
            faces.append(f.astype(np.uint32).ravel() + n_vert)
            rng = (n_idx, f.size)
            n_vert += len(v)
            n_idx += f.size
            return rng

        for aid, parts in sim.parts.items():
            self._person_slots[aid] = slot
            coarse = [part_mesh(p) for p in parts]
            full = [part_mesh(p, detail=1) for p in parts] if varied else coarse
            layer = -1.0
            if varied:
                rng = np.random.default_rng([sim.seed, aid, 0x7E47])
                atlases.append(tx.atlas(sim.appearance[aid], rng))
                layer = float(len(atlases) - 1)
            low = [_low_poly(p, m) for p, m in zip(parts, coarse, strict=True)]
            ranges = [add(*_person_vertices(parts, ms, slot, layer)) for ms in (full, low)]
            self._draw[aid], self._draw_low[aid] = ranges
            # shadows from the standard tessellation, as the default casts them (its
            # parts' hulls); for the plain look that is the mesh drawn
            self._shadow_draw[aid] = (
                add(*_person_vertices(parts, coarse, slot, -1.0)) if varied else ranges[0]
            )
            self.part_vertices[aid] = [np.asarray(m.convex_hull.vertices) for m in coarse]
            slot += len(parts)
        self._lug_slot: dict[int, int] = {}
        self.luggage_vertices: dict[int, np.ndarray] = {}
        for lid, lt in sim.luggage_type.items():
            tm = box_mesh(lt.size, sim.luggage_color[lid])
            self.luggage_vertices[lid] = np.asarray(tm.vertices)
            flat = tm.copy()
            flat.unmerge_vertices()  # per-face normals: a box is shaded face by face
            v = np.asarray(flat.vertices)
            n = np.repeat(np.asarray(flat.face_normals), 3, axis=0)
            c = np.asarray(flat.visual.vertex_colors)[:, :3] / 255.0
            self._lug_slot[lid] = slot
            rng_l = add(_vertices(v, n, c, np.zeros((len(v), 2)), slot, -1.0), flat.faces)
            self._draw[-1 - lid] = self._shadow_draw[-1 - lid] = rng_l
            slot += 1
        self._n_slots = max(1, slot)
        self._mats = np.zeros((self._n_slots, 4, 4), np.float32)
        vbo = np.ascontiguousarray(np.concatenate(chunks) if chunks else np.zeros((3, _STRIDE)),
                                   dtype=np.float32)  # fmt: skip
        ibo = np.ascontiguousarray(np.concatenate(faces) if faces else np.zeros(3), np.uint32)
        atlas = np.stack(atlases) if atlases else None
        self.renderer._platform.make_current()
        self._gl_setup(vbo, ibo, atlas, cam_pose)
        # the base class's segmentation scene is not built: box truth needs only these
        self.person_meshes: dict[int, Any] = {}
        self.luggage_meshes: dict[int, Any] = {}

    def _gl_setup(
        self, vbo: np.ndarray, ibo: np.ndarray, atlas: np.ndarray | None, cam_pose: np.ndarray
    ) -> None:
        """GL objects: program, VAO, transform/depth/atlas/glass textures, two FBOs."""
        from OpenGL import GL as gl
        from OpenGL.GL import shaders

        W, H = self.cam.width, self.cam.height
        self._prog = shaders.compileProgram(
            shaders.compileShader(_VS, gl.GL_VERTEX_SHADER),
            shaders.compileShader(_FS, gl.GL_FRAGMENT_SHADER),
            validate=False,
        )
        self._vao = gl.glGenVertexArrays(1)
        gl.glBindVertexArray(self._vao)
        buf = gl.glGenBuffers(2)
        gl.glBindBuffer(gl.GL_ARRAY_BUFFER, buf[0])
        gl.glBufferData(gl.GL_ARRAY_BUFFER, vbo.nbytes, vbo, gl.GL_STATIC_DRAW)
        gl.glBindBuffer(gl.GL_ELEMENT_ARRAY_BUFFER, buf[1])
        gl.glBufferData(gl.GL_ELEMENT_ARRAY_BUFFER, ibo.nbytes, ibo, gl.GL_STATIC_DRAW)
        off = 0
        for loc, size in enumerate((3, 3, 3, 2, 1, 1)):
            gl.glEnableVertexAttribArray(loc)
            gl.glVertexAttribPointer(
                loc, size, gl.GL_FLOAT, False, 4 * _STRIDE, ctypes.c_void_p(4 * off)
            )
            off += size
        gl.glBindVertexArray(0)

        def texture(unit: int, target: int) -> int:
            t = gl.glGenTextures(1)
            gl.glActiveTexture(gl.GL_TEXTURE0 + unit)
            gl.glBindTexture(target, t)
            for p in (gl.GL_TEXTURE_MIN_FILTER, gl.GL_TEXTURE_MAG_FILTER):
                gl.glTexParameteri(target, p, gl.GL_NEAREST)
            return t

        def image(unit: int, fmt: int, comp: int, img: np.ndarray) -> int:
            t = texture(unit, gl.GL_TEXTURE_2D)
            h, w = img.shape[:2]
            gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, fmt, w, h, 0, comp, gl.GL_FLOAT,
                            np.ascontiguousarray(img[::-1], np.float32))  # fmt: skip
            return t

        gl.glPixelStorei(gl.GL_UNPACK_ALIGNMENT, 1)
        gl.glPixelStorei(gl.GL_PACK_ALIGNMENT, 1)
        self._mat_tex = texture(0, gl.GL_TEXTURE_2D)
        gl.glTexImage2D(gl.GL_TEXTURE_2D, 0, gl.GL_RGBA32F, 4, self._n_slots, 0, gl.GL_RGBA,
                        gl.GL_FLOAT, self._mats)  # fmt: skip
        image(1, gl.GL_R32F, gl.GL_RED, self.bg_depth)
        self._atlas_tex = texture(2, gl.GL_TEXTURE_2D_ARRAY)
        if atlas is not None:
            from OpenGL.GL import GL_LINEAR

            for p in (gl.GL_TEXTURE_MIN_FILTER, gl.GL_TEXTURE_MAG_FILTER):
                gl.glTexParameteri(gl.GL_TEXTURE_2D_ARRAY, p, GL_LINEAR)
            gl.glTexParameteri(gl.GL_TEXTURE_2D_ARRAY, gl.GL_TEXTURE_WRAP_S, gl.GL_REPEAT)
            gl.glTexParameteri(gl.GL_TEXTURE_2D_ARRAY, gl.GL_TEXTURE_WRAP_T, gl.GL_CLAMP_TO_EDGE)
            n, h, w, _ = atlas.shape
            # the default's texture ends up with the atlas's first row at v = 0 (pyrender
            # flips the image sim.render hands it, already flipped): so here as it is
            data = np.ascontiguousarray(atlas)
            gl.glTexImage3D(gl.GL_TEXTURE_2D_ARRAY, 0, gl.GL_RGB8, w, h, n, 0, gl.GL_RGB,
                            gl.GL_UNSIGNED_BYTE, data)  # fmt: skip
        glass = self.glass_depth is not None
        if glass:
            image(3, gl.GL_R32F, gl.GL_RED, self.glass_depth)
            g = np.concatenate([self.glass_rgb / 255.0, self.glass_alpha[:, :, None]], axis=2)
            image(4, gl.GL_RGBA32F, gl.GL_RGBA, g)
        gl.glUseProgram(self._prog)

        def loc(name: str) -> int:
            return gl.glGetUniformLocation(self._prog, name)

        for name, unit in (("u_mats", 0), ("u_bg_depth", 1), ("u_atlas", 2),
                           ("u_glass_depth", 3), ("u_glass", 4)):  # fmt: skip
            gl.glUniform1i(loc(name), unit)
        gl.glUniform1i(loc("u_has_glass"), int(glass))
        view = np.linalg.inv(cam_pose).astype(np.float32)
        proj = self.pr_cam.get_projection_matrix(W, H).astype(np.float32)
        gl.glUniformMatrix4fv(loc("u_view"), 1, True, view)
        gl.glUniformMatrix4fv(loc("u_proj"), 1, True, proj)
        gl.glUniform3f(loc("u_to_light"), *self.shading.to_light.astype(float))
        gl.glUniform1f(loc("u_ambient"), float(self.shading.ambient))
        gl.glUniform1f(loc("u_diffuse"), float(self.shading.diffuse))
        self._u_shadow = loc("u_shadow")
        gl.glUseProgram(0)

        def fbo(w: int, h: int, targets: list[int], depth: bool) -> int:
            f = gl.glGenFramebuffers(1)
            gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, f)
            for i, fmt in enumerate(targets):
                rb = gl.glGenRenderbuffers(1)
                gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
                gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, fmt, w, h)
                gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_COLOR_ATTACHMENT0 + i,
                                             gl.GL_RENDERBUFFER, rb)  # fmt: skip
            if depth:
                rb = gl.glGenRenderbuffers(1)
                gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
                gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_DEPTH_COMPONENT24, w, h)
                gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_DEPTH_ATTACHMENT,
                                             gl.GL_RENDERBUFFER, rb)  # fmt: skip
            gl.glDrawBuffers(
                len(targets), [gl.GL_COLOR_ATTACHMENT0 + i for i in range(len(targets))]
            )
            status = gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER)
            if status != gl.GL_FRAMEBUFFER_COMPLETE:  # pragma: no cover - driver dependent
                from contracts.errors import VigilError

                raise VigilError(f"fast render profile: framebuffer incomplete ({status})")
            gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
            return f

        self._fbo = fbo(W, H, [gl.GL_RGBA8, gl.GL_R32UI], True)
        self._sfbo = fbo(W // 2, H // 2, [gl.GL_R8], False)

    # -- per frame ---------------------------------------------------------------------------

    def _upload_transforms(
        self, state: TickState
    ) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
        """Write every present person's and bag's part→world matrices (row 3 = mask id)
        into the transform texture; returns the index ranges of the colour pass and of the
        shadow pass (people out of view culled as in the default)."""
        from OpenGL import GL as gl

        self._culled_body, self._culled_shadow = self._off_view(state)
        mats = self._mats
        body, shadow = [], []
        posed = [p for p in state.persons if p.poses is not None]
        if posed:  # projected standing height, px, of each person (at the root's depth)
            X = np.array([[p.x, p.y, 0.9] for p in posed])
            z = np.maximum(self.cam.world_to_camera(X)[:, 2], 1e-3)
            tall = self.cam.K[1, 1] * 1.8 / z >= self.LOD_PX
        self._boxes: list[np.ndarray] = []  # (8, 3) world corners of every drawn object
        for i, p in enumerate(posed):
            s = self._person_slots[p.id]
            k = len(p.poses)
            mats[s : s + k] = p.poses
            mats[s : s + k, 3] = (p.id, 0.0, 0.0, 1.0)
            if p.id not in self._culled_body:
                body.append(self._draw[p.id] if tall[i] else self._draw_low[p.id])
                self._boxes.append(np.array([p.x, p.y, 0.0]) + _BODY_BOX)
            if p.id not in self._culled_shadow:
                shadow.append(self._shadow_draw[p.id])
        for lg in state.luggage:
            s = self._lug_slot[lg.id]
            mats[s] = lg.pose
            carrier = lg.carried_by if lg.carried_by is not None else lg.id
            mats[s, 3] = (carrier, 0.0, 0.0, 1.0)
            body.append(self._draw[-1 - lg.id])
            shadow.append(self._draw[-1 - lg.id])
            self._boxes.append(_transform_box(lg.pose, self.luggage_vertices[lg.id]))
        if body or shadow:
            gl.glActiveTexture(gl.GL_TEXTURE0)
            gl.glBindTexture(gl.GL_TEXTURE_2D, self._mat_tex)
            gl.glTexSubImage2D(gl.GL_TEXTURE_2D, 0, 0, 0, 4, self._n_slots, gl.GL_RGBA,
                               gl.GL_FLOAT, mats)  # fmt: skip
        return body, shadow

    def _draw_ranges(self, ranges: list[tuple[int, int]]) -> None:
        """Draw index ranges ``(first, count)`` in one call (adjacent ones merged)."""
        from OpenGL import GL as gl

        merged: list[list[int]] = []
        for a, n in sorted(ranges):
            if merged and merged[-1][0] + merged[-1][1] == a:
                merged[-1][1] += n
            else:
                merged.append([a, n])
        if not merged:
            return
        m = np.asarray(merged, np.int64)
        counts = np.ascontiguousarray(m[:, 1], np.int32)
        offsets = (ctypes.c_void_p * len(m))(*(4 * int(a) for a in m[:, 0]))
        gl.glMultiDrawElements(gl.GL_TRIANGLES, counts, gl.GL_UNSIGNED_INT, offsets, len(m))

    def _draw_shadow(self, keys: list[tuple[int, int]]) -> bool:
        """Queue the planar shadow of the index ranges ``keys``: the parts flattened along
        the light onto the floor, into the half-resolution coverage buffer; False when
        there is nothing to draw (read it with :meth:`_read_shadow`)."""
        from OpenGL import GL as gl

        if not keys:
            return False
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self._sfbo)
        gl.glViewport(0, 0, self.cam.width // 2, self.cam.height // 2)
        gl.glDisable(gl.GL_DEPTH_TEST)
        gl.glDisable(gl.GL_CULL_FACE)
        gl.glClearBufferfv(gl.GL_COLOR, 0, (0.0, 0.0, 0.0, 0.0))
        gl.glUniform1i(self._u_shadow, 1)
        self._draw_ranges(keys)
        return True

    def _read_shadow(self) -> tuple[np.ndarray, tuple[int, int, int, int]] | None:
        """The soft shadow (as :meth:`CameraRenderer._shadow_mask` returns it) of the
        coverage :meth:`_draw_shadow` drew."""
        from OpenGL import GL as gl

        W, H = self.cam.width // 2, self.cam.height // 2
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self._sfbo)
        gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0)
        raw = gl.glReadPixels(0, 0, W, H, gl.GL_RED, gl.GL_UNSIGNED_BYTE)
        mask = np.frombuffer(raw, np.uint8).reshape(H, W)[::-1].copy()
        return self._soft_shadow(mask)

    def _draw_people(self, body: list[tuple[int, int]]) -> None:
        """Queue the colour + id pass of the index ranges ``body``."""
        from OpenGL import GL as gl

        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, self._fbo)
        gl.glViewport(0, 0, self.cam.width, self.cam.height)
        gl.glEnable(gl.GL_DEPTH_TEST)
        gl.glDepthFunc(gl.GL_LESS)
        gl.glClearBufferfv(gl.GL_COLOR, 0, (0.0, 0.0, 0.0, 0.0))
        gl.glClearBufferuiv(gl.GL_COLOR, 1, (0, 0, 0, 0))
        gl.glClear(gl.GL_DEPTH_BUFFER_BIT)
        gl.glUniform1i(self._u_shadow, 0)
        gl.glEnable(gl.GL_CULL_FACE)  # closed meshes: back faces are hidden anyway
        self._draw_ranges(body)
        gl.glDisable(gl.GL_CULL_FACE)

    def _people_windows(self) -> list[tuple[int, int, int, int]]:
        """Image windows ``(y0, y1, x0, x1)`` (px, ends exclusive) holding every pixel the
        colour pass can draw: the projections of the drawn objects' boxes (a person's
        ±:data:`sim.render.BODY_REACH_M` box up to :data:`sim.render.BODY_TOP_M`, a bag's
        own box) plus 2 px, merged like the default's; the whole image when a box reaches
        behind the camera."""
        from sim.render import _merge_windows

        H, W = self.cam.height, self.cam.width
        if not self._boxes:
            return []
        X = np.concatenate(self._boxes)
        uv, front = self.cam.project(X, distort=False)
        if not front.all():
            return [(0, H, 0, W)]
        uv = uv.reshape(-1, 8, 2)
        lo, hi = np.floor(uv.min(1)).astype(int) - 2, np.ceil(uv.max(1)).astype(int) + 3
        boxes = [
            (max(0, a[1]), min(H, b[1]), max(0, a[0]), min(W, b[0]))
            for a, b in zip(lo, hi, strict=True)
            if b[0] > 0 and b[1] > 0 and a[0] < W and a[1] < H
        ]
        return _merge_windows(boxes)

    def _read_people(self, out: np.ndarray, mask: np.ndarray | None) -> None:
        """Composite the colour pass over ``out`` (H, W, 3) uint8 where it drew, and read
        its ids into ``mask`` (H, W) uint16 unless None; only inside :meth:`_people_windows`."""
        from OpenGL import GL as gl

        H = self.cam.height
        gl.glBindFramebuffer(gl.GL_READ_FRAMEBUFFER, self._fbo)
        for y0, y1, x0, x1 in self._people_windows():
            h, w = y1 - y0, x1 - x0
            gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT0)
            c = gl.glReadPixels(x0, H - y1, w, h, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE)
            color = np.frombuffer(c, np.uint8).reshape(h, w, 4)[::-1]
            np.copyto(out[y0:y1, x0:x1], color[:, :, :3], where=color[:, :, 3:] > 0)
            if mask is not None:
                gl.glReadBuffer(gl.GL_COLOR_ATTACHMENT1)
                ids = gl.glReadPixels(x0, H - y1, w, h, gl.GL_RED_INTEGER, gl.GL_UNSIGNED_INT)
                mask[y0:y1, x0:x1] = np.frombuffer(ids, np.uint32).reshape(h, w)[::-1]

    def render(
        self, state: TickState, frame_index: int, with_mask: bool = True, warm: bool = False
    ) -> RenderedFrame:
        """Render ``state`` as frame ``frame_index`` (module docstring); the mask is read
        back only ``with_mask`` (it is drawn either way). ``warm`` is accepted for
        :meth:`sim.render.CameraRenderer.render`'s sake and changes nothing: the static
        vertex buffer holds every colour from the start, so no frame depends on the
        frames drawn before it. Both passes are queued before
        the shadow is read, so the rasteriser draws the people while this thread blurs
        the shadow and lights the background."""
        from OpenGL import GL as gl

        self.renderer._platform.make_current()
        gl.glUseProgram(self._prog)
        gl.glBindVertexArray(self._vao)
        body, shadow_keys = self._upload_transforms(state)
        shadowed = self.shadow_strength > 0 and self._draw_shadow(shadow_keys)
        if body:
            self._draw_people(body)
        gl.glFlush()  # hand the queued passes to the rasteriser thread now
        out = self.bg_rgb.copy()
        self._sun(out, frame_index / self.cam.fps)
        if shadowed:
            self._apply_shadow(out, self._read_shadow())
        mask = np.zeros((self.cam.height, self.cam.width), np.uint16)
        if body:
            self._read_people(out, mask if with_mask else None)
        gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, 0)
        gl.glBindVertexArray(0)
        gl.glUseProgram(0)
        out, mask = self._finish(out, mask, frame_index, with_mask)
        return RenderedFrame(out, mask)


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(8, 3) corners of the axis-aligned box [lo, hi]."""
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def _body_box() -> np.ndarray:
    from sim.render import BODY_REACH_M, BODY_TOP_M

    r = BODY_REACH_M
    return _corners(np.array([-r, -r, 0.0]), np.array([r, r, BODY_TOP_M]))


#: (8, 3) corners of the box around a person's root that holds the whole body (m)
_BODY_BOX = _body_box()


def _transform_box(T: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """(8, 3) world corners of the bounding box of ``verts`` (object frame) under pose
    ``T`` (4, 4)."""
    w = verts @ T[:3, :3].T + T[:3, 3]
    return _corners(w.min(0), w.max(0))


def _low_poly(part: Any, ref: Any) -> Any:
    """A low-polygon mesh of body part ``part`` (icospheres of 42 vertices, capsules of
    8 × 6 segments; boxes as they are) in the part frame, coloured like ``ref`` (the
    standard :func:`sim.geometry.part_mesh`)."""
    import trimesh

    if part.kind in ("ellipsoid", "sphere"):
        m = trimesh.creation.icosphere(subdivisions=1)
        m.apply_scale(part.dims if part.kind == "ellipsoid" else part.dims[0])
    elif part.kind == "capsule":
        r, length = part.dims
        m = trimesh.creation.capsule(height=length, radius=r, count=[8, 6])
        m.apply_translation([0.0, 0.0, -length / 2])
    else:
        return ref
    m.apply_translation(part.offset)
    color = np.asarray(ref.visual.vertex_colors)[0]
    m.visual.vertex_colors = np.tile(color, (len(m.vertices), 1))
    return m


def _person_vertices(
    parts: list[Any], meshes: list[Any], slot: int, layer: float
) -> tuple[np.ndarray, np.ndarray]:
    """Vertex rows (V, 13) and faces (F, 3) of one person's part ``meshes`` (part frame),
    part ``k`` skinned by transform slot ``slot + k``; ``layer`` ≥ 0 is the person's
    atlas layer (cylindrical texture coordinates per part, white albedo), -1 none."""
    from sim import texture as tx

    vs, fs, off = [], [], 0
    for k, (part, m) in enumerate(zip(parts, meshes, strict=True)):
        v, n = np.asarray(m.vertices), np.asarray(m.vertex_normals)
        c = np.asarray(m.visual.vertex_colors)[:, :3] / 255.0
        f = np.asarray(m.faces)
        uv = np.zeros((len(v), 2))
        if layer >= 0:
            idx, uv, f = tx.part_uv(v, f, tx.band_of(part.name))
            v, n, c = v[idx], n[idx], np.ones((len(idx), 3))
        vs.append(_vertices(v, n, c, uv, slot + k, layer))
        fs.append(np.asarray(f) + off)
        off += len(v)
    return np.concatenate(vs), np.concatenate(fs)


def _vertices(
    v: np.ndarray, n: np.ndarray, c: np.ndarray, uv: np.ndarray, slot: int, layer: float
) -> np.ndarray:
    """(V, 13) float32 interleaved vertex rows (see :data:`_STRIDE`)."""
    k = len(v)
    return np.hstack(
        [v, n, c, uv, np.full((k, 1), float(slot)), np.full((k, 1), float(layer))]
    ).astype(np.float32)


def make_renderer(profile: str, *args: Any, **kw: Any) -> CameraRenderer:
    """A camera renderer of render profile ``profile`` (:data:`PROFILES`)."""
    if profile == "fast":
        return FastCameraRenderer(*args, **kw)
    if profile != "default":
        from contracts.errors import VigilError

        raise VigilError(
            f"unknown render profile {profile!r} (one of {', '.join(PROFILES)})",
            field="render_profile",
        )
    return CameraRenderer(*args, **kw)
