//! The three shading frequencies of the lecture, as [`Shader`]s over world-space surfaces:
//! once per face ([`PerFaceShader`]), once per vertex with colours interpolated (Gouraud 1971,
//! [`PerVertexShader`]), once per fragment with interpolated and renormalised normals (Phong
//! 1975, [`PerFragmentShader`]).

use glam::{Mat4, Vec3, Vec4};

use super::batch::{BatchPlan, BatchRun};
use crate::brdf::Material;
use crate::illumination::shade;
use crate::light::Lighting;
use crate::pipeline::shader::{ColorLanes, Lanes, Run, Shader, LANES};
use crate::scene::{Camera, Mesh, Scene};
use crate::simd::Isa;

/// What every frequency needs: a world-space surface, its material, the lights, the camera.
#[derive(Clone, Copy)]
pub struct SurfaceInputs<'a> {
    /// World-space positions.
    pub positions: &'a [Vec3],
    /// World-space unit normals, one per position.
    pub normals: &'a [Vec3],
    /// The material.
    pub material: &'a Material,
    /// Lights and ambient.
    pub lighting: &'a Lighting,
    /// The camera (for the view vector).
    pub camera: &'a Camera,
    /// World → clip.
    pub view_proj: Mat4,
}

impl<'a> SurfaceInputs<'a> {
    /// The inputs of `mesh` in `material`, under `scene`'s lights and seen by its camera
    /// through `view_proj` (world → clip).
    pub fn new(mesh: &'a Mesh, material: &'a Material, scene: &'a Scene, view_proj: Mat4) -> Self {
        SurfaceInputs {
            positions: &mesh.positions,
            normals: &mesh.normals,
            material,
            lighting: &scene.lighting,
            camera: &scene.camera,
            view_proj,
        }
    }
}

impl SurfaceInputs<'_> {
    #[inline(always)]
    fn clip(&self, i: u32) -> Vec4 {
        self.view_proj * self.positions[i as usize].extend(1.0)
    }

    #[inline(always)]
    pub(crate) fn illuminate(&self, p: Vec3, n: Vec3) -> Vec3 {
        shade(self.material, self.lighting, p, n, self.camera.view_dir(p))
    }

    /// [`Self::illuminate`] for `G` runs of [`LANES`] fragments (their masked lanes):
    /// through `plan` when there is one, the runs side by side, else lane by lane.
    #[inline(always)]
    pub(crate) fn illuminate_runs<A: Isa, const G: usize>(
        &self,
        isa: A,
        plan: Option<&BatchPlan>,
        runs: [BatchRun<'_>; G],
    ) {
        let Some(plan) = plan else {
            for BatchRun { p, n, mask, out } in runs {
                for i in 0..LANES {
                    if mask >> i & 1 != 0 {
                        let pi = Vec3::new(p[0][i], p[1][i], p[2][i]);
                        let c = self.illuminate(pi, Vec3::new(n[0][i], n[1][i], n[2][i]));
                        [out[0][i], out[1][i], out[2][i]] = c.to_array();
                    }
                }
            }
            return;
        };
        plan.shade_runs(isa, self.material, self.lighting, self.camera, runs)
    }

    /// Positions and normals of the vertices `idx`, component by component (`p[c][i]`:
    /// component `c` of lane `i`).
    #[inline(always)]
    pub(crate) fn load_lanes(&self, idx: [u32; LANES]) -> [[[f32; LANES]; 3]; 2] {
        let (mut p, mut n) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
        for (k, &i) in idx.iter().enumerate() {
            let (pi, ni) = (self.positions[i as usize], self.normals[i as usize]);
            for c in 0..3 {
                p[c][k] = pi[c];
                n[c][k] = ni[c];
            }
        }
        [p, n]
    }

    /// [`Self::clip`] for [`LANES`] positions given component by component, with the
    /// vectors of `isa`: the same operations in glam's order for `view_proj * p.extend(1)`
    /// (`((x·c0 + y·c1) + z·c2) + c3` per row, no fused multiply–add), so the same bits.
    #[inline(always)]
    pub(crate) fn clip_lanes<A: Isa>(&self, isa: A, p: &[[f32; LANES]; 3]) -> [A::F; 4] {
        // Plain loops, no closures: a closure may stay out of line, outside the clone.
        let m = self.view_proj.to_cols_array_2d();
        let [x, y, z] = [isa.load(p[0]), isa.load(p[1]), isa.load(p[2])];
        let mut out = [x; 4];
        for (r, o) in out.iter_mut().enumerate() {
            *o = ((x * isa.splat(m[0][r]) + y * isa.splat(m[1][r])) + z * isa.splat(m[2][r]))
                + isa.splat(m[3][r]);
        }
        out
    }

    /// The clip-space positions of the vertices `idx` ([`Self::clip_lanes`]).
    #[inline(always)]
    pub(crate) fn clip_group<A: Isa>(&self, isa: A, idx: [u32; LANES]) -> [A::F; 4] {
        let [p, _] = self.load_lanes(idx);
        self.clip_lanes(isa, &p)
    }

    /// The colours of vertices given by their positions and normals (component by
    /// component; Gouraud's per-vertex evaluation), `G` groups of [`LANES`] at once with the
    /// vectors of `isa`, the groups' runs side by side.
    #[inline(always)]
    pub(crate) fn illuminate_vertices<A: Isa, const G: usize>(
        &self,
        isa: A,
        plan: Option<&BatchPlan>,
        pn: &[[[[f32; LANES]; 3]; 2]; G],
        colours: [&mut [Vec3; LANES]; G],
    ) {
        let mut out = [[[0.0; LANES]; 3]; G];
        let mut g = 0;
        let runs = out.each_mut().map(|o| {
            let run = BatchRun::new(&pn[g][0], &pn[g][1], 0xFF, o);
            g += 1;
            run
        });
        self.illuminate_runs(isa, plan, runs);
        for (c, o) in colours.into_iter().zip(&out) {
            for (i, v) in c.iter_mut().enumerate() {
                *v = Vec3::new(o[0][i], o[1][i], o[2][i]);
            }
        }
    }
}

/// Illumination once per face.
pub struct PerFaceShader<'a>(pub SurfaceInputs<'a>);
/// Illumination once per vertex, colours interpolated; [`LANES`] vertices at a time through
/// a [`BatchPlan`] when the material and lights allow it.
pub struct PerVertexShader<'a> {
    inputs: SurfaceInputs<'a>,
    plan: Option<BatchPlan>,
}

impl<'a> PerVertexShader<'a> {
    /// A per-vertex shader over `inputs`.
    pub fn new(inputs: SurfaceInputs<'a>) -> Self {
        let plan = BatchPlan::new(inputs.material, inputs.lighting, inputs.camera);
        PerVertexShader { inputs, plan }
    }

    /// [`Shader::vertices`] for `G` groups, lit side by side.
    #[inline(always)]
    fn vertex_groups<A: Isa, const G: usize>(
        &self,
        isa: A,
        idx: [[u32; LANES]; G],
        var: [&mut [Vec3; LANES]; G],
    ) -> [[A::F; 4]; G] {
        // Plain loops: `array::from_fn`/`map` may stay out of line (see `batch::each`).
        let mut pn = [[[[0.0; LANES]; 3]; 2]; G];
        for g in 0..G {
            pn[g] = self.inputs.load_lanes(idx[g]);
        }
        self.inputs
            .illuminate_vertices(isa, self.plan.as_ref(), &pn, var);
        let mut clip = [[isa.splat(0.0); 4]; G];
        for g in 0..G {
            clip[g] = self.inputs.clip_lanes(isa, &pn[g][0]);
        }
        clip
    }
}
/// Illumination once per fragment; [`LANES`] fragments at a time through a
/// [`BatchPlan`] when the material and lights allow it.
pub struct PerFragmentShader<'a> {
    inputs: SurfaceInputs<'a>,
    plan: Option<BatchPlan>,
}

impl<'a> PerFragmentShader<'a> {
    /// A per-fragment shader over `inputs`.
    pub fn new(inputs: SurfaceInputs<'a>) -> Self {
        let plan = BatchPlan::new(inputs.material, inputs.lighting, inputs.camera);
        PerFragmentShader { inputs, plan }
    }

    /// Whether fragments are shaded in batches (see [`BatchPlan`]) rather than one by one.
    pub fn is_batched(&self) -> bool {
        self.plan.is_some()
    }
}

impl Shader for PerFaceShader<'_> {
    type Varyings = ();
    type Face = Vec3;
    /// The face colour is the fragment's colour: nothing to defer.
    const DEFERRED: bool = false;

    #[inline(always)]
    fn vertex(&self, i: u32) -> (Vec4, ()) {
        (self.0.clip(i), ())
    }

    fn face(&self, t: [u32; 3]) -> Vec3 {
        let [a, b, c] = t.map(|i| self.0.positions[i as usize]);
        let mut n = (b - a).cross(c - a);
        // A sliver too thin for a cross product: fall back to the mean vertex normal.
        let usable = n.length_squared() > 0.0; // false for zero and NaN
        if !usable {
            n = t.iter().map(|&i| self.0.normals[i as usize]).sum::<Vec3>();
        }
        self.0.illuminate((a + b + c) / 3.0, n.normalize_or_zero())
    }

    #[inline(always)]
    fn fragment(&self, _: &(), face: &Vec3) -> Vec3 {
        *face
    }

    #[inline(always)]
    fn fragments<A: Isa>(
        &self,
        _: A,
        _: Lanes<'_, ()>,
        faces: &[Vec3; LANES],
        _: u8,
        out: &mut ColorLanes,
    ) {
        // Every lane holds some triangle's colour; the rasterizer keeps only the masked ones.
        *out = std::array::from_fn(|c| faces.map(|f| f[c]));
    }
}

impl Shader for PerVertexShader<'_> {
    type Varyings = Vec3;
    type Face = ();
    // Lit by the vertex stage, not on demand: cluster culling already spares it the groups
    // of back-facing clusters, and checking a group's lock per vertex in the front end costs
    // more than the rest saves, its lines crossing between the cores every frame.
    const CHEAP: bool = true;
    // Deferred (the default), although its "shading" is only the interpolated colour: the
    // block row then stores three components, and the tile's colour is written once per
    // 8-pixel run at the resolve instead of once per row of every triangle, which is faster
    // on meshes of small triangles. Large triangles' rows write the colour at once
    // (`CHEAP`): no resolve pass for them. (Measurements: docs/performance.md.)

    #[inline(always)]
    fn vertex(&self, i: u32) -> (Vec4, Vec3) {
        let p = self.inputs.positions[i as usize];
        let n = self.inputs.normals[i as usize];
        (self.inputs.clip(i), self.inputs.illuminate(p, n))
    }

    #[inline(always)]
    fn vertices<A: Isa>(&self, isa: A, idx: [u32; LANES], var: &mut [Vec3; LANES]) -> [A::F; 4] {
        let [c] = self.vertex_groups(isa, [idx], [var]);
        c
    }

    #[inline(always)]
    fn vertices_pair<A: Isa>(
        &self,
        isa: A,
        idx: [[u32; LANES]; 2],
        var: [&mut [Vec3; LANES]; 2],
    ) -> [[A::F; 4]; 2] {
        self.vertex_groups(isa, idx, var)
    }

    #[inline(always)]
    fn positions<A: Isa>(&self, isa: A, idx: [u32; LANES]) -> [A::F; 4] {
        self.inputs.clip_group(isa, idx)
    }

    #[inline(always)]
    fn varyings<A: Isa>(&self, isa: A, idx: [u32; LANES], var: &mut [Vec3; LANES]) {
        let pn = [self.inputs.load_lanes(idx)];
        self.inputs
            .illuminate_vertices(isa, self.plan.as_ref(), &pn, [var]);
    }

    #[inline(always)]
    fn face(&self, _: [u32; 3]) {}

    #[inline(always)]
    fn fragment(&self, c: &Vec3, _: &()) -> Vec3 {
        *c
    }

    #[inline(always)]
    fn fragments<A: Isa>(
        &self,
        _: A,
        c: Lanes<'_, Vec3>,
        _: &[(); LANES],
        _: u8,
        out: &mut ColorLanes,
    ) {
        *out = [*c.component(0), *c.component(1), *c.component(2)];
    }
}

impl Shader for PerFragmentShader<'_> {
    type Varyings = (Vec3, Vec3);
    type Face = ();

    #[inline(always)]
    fn vertex(&self, i: u32) -> (Vec4, (Vec3, Vec3)) {
        let p = self.inputs.positions[i as usize];
        let n = self.inputs.normals[i as usize];
        (self.inputs.clip(i), (p, n))
    }

    #[inline(always)]
    fn vertices<A: Isa>(
        &self,
        isa: A,
        idx: [u32; LANES],
        var: &mut [(Vec3, Vec3); LANES],
    ) -> [A::F; 4] {
        for (v, &i) in var.iter_mut().zip(&idx) {
            *v = (
                self.inputs.positions[i as usize],
                self.inputs.normals[i as usize],
            );
        }
        self.inputs.clip_group(isa, idx)
    }

    #[inline(always)]
    fn face(&self, _: [u32; 3]) {}

    #[inline(always)]
    fn fragment(&self, (p, n): &(Vec3, Vec3), _: &()) -> Vec3 {
        // Interpolated normals are shorter than 1 between vertices: `shade` renormalises.
        self.inputs.illuminate(*p, *n)
    }

    #[inline(always)]
    fn fragments<A: Isa>(
        &self,
        isa: A,
        v: Lanes<'_, (Vec3, Vec3)>,
        _: &[(); LANES],
        mask: u8,
        out: &mut ColorLanes,
    ) {
        let run = position_normal(v, mask, out);
        self.inputs.illuminate_runs(isa, self.plan.as_ref(), [run]);
    }

    #[inline(always)]
    fn fragments_pair<A: Isa>(&self, isa: A, runs: [Run<'_, (Vec3, Vec3), ()>; 2]) {
        // Not `array::map`: it may stay out of line, outside the instruction-set clone.
        let [a, b] = runs;
        let runs = [
            position_normal(a.varyings, a.mask, a.out),
            position_normal(b.varyings, b.mask, b.out),
        ];
        self.inputs.illuminate_runs(isa, self.plan.as_ref(), runs);
    }
}

/// The batch-shading inputs of interpolated (position, normal) varyings.
#[inline(always)]
fn position_normal<'a>(
    v: Lanes<'a, (Vec3, Vec3)>,
    mask: u8,
    out: &'a mut ColorLanes,
) -> BatchRun<'a> {
    BatchRun {
        p: [v.component(0), v.component(1), v.component(2)],
        n: [v.component(3), v.component(4), v.component(5)],
        mask,
        out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::{Base, Float, Kernel};

    /// The showcase's first object under its lights, seen through `view_proj`.
    fn showcase_inputs(scene: &crate::Scene, view_proj: Mat4) -> SurfaceInputs<'_> {
        let object = &scene.objects[0];
        SurfaceInputs::new(&object.mesh, &object.material, scene, view_proj)
    }

    /// Both groups of `vertices_pair` and the two `vertices` calls, as bit patterns.
    struct PairVsAlone<'a>(&'a PerVertexShader<'a>, [[u32; LANES]; 2]);
    impl Kernel for PairVsAlone<'_> {
        type Output = [Vec<u32>; 2];
        fn run<A: Isa>(self, isa: A) -> [Vec<u32>; 2] {
            let bits = |clip: [[A::F; 4]; 2], var: [[Vec3; LANES]; 2]| -> Vec<u32> {
                let lanes = clip.into_iter().flatten().flat_map(|c| c.to_array());
                let colours = var.iter().flatten().flat_map(|c| c.to_array());
                lanes.chain(colours).map(f32::to_bits).collect()
            };
            let [a, b] = self.1;
            let mut pair = [[Vec3::ZERO; LANES]; 2];
            let [pa, pb] = pair.each_mut();
            let pair_clip = self.0.vertices_pair(isa, [a, b], [pa, pb]);
            let mut alone = [[Vec3::ZERO; LANES]; 2];
            let [aa, ab] = alone.each_mut();
            let alone_clip = [self.0.vertices(isa, a, aa), self.0.vertices(isa, b, ab)];
            [bits(pair_clip, pair), bits(alone_clip, alone)]
        }
    }

    /// Gouraud's colours and positions of a group of vertices, as bit patterns.
    struct GouraudLanes<'a>(&'a PerVertexShader<'a>, [u32; LANES]);
    impl Kernel for GouraudLanes<'_> {
        type Output = Vec<u32>;
        fn run<A: Isa>(self, isa: A) -> Vec<u32> {
            let mut var = [Vec3::ZERO; LANES];
            self.0.varyings(isa, self.1, &mut var);
            let c = self.0.positions(isa, self.1).map(|c| c.to_array());
            (0..LANES)
                .flat_map(|k| (0..4).map(move |j| c[j][k]).chain(var[k].to_array()))
                .map(f32::to_bits)
                .collect()
        }
    }

    /// Lanes of `clip_lanes` as bit patterns, lane by lane.
    struct ClipVsScalar<'a>(&'a SurfaceInputs<'a>, [[f32; LANES]; 3]);
    impl Kernel for ClipVsScalar<'_> {
        type Output = Vec<u32>;
        fn run<A: Isa>(self, isa: A) -> Vec<u32> {
            let c = self.0.clip_lanes(isa, &self.1).map(|c| c.to_array());
            (0..LANES)
                .flat_map(|k| (0..4).map(move |j| c[j][k].to_bits()))
                .collect()
        }
    }

    /// The vectorised clip-space transform gives `clip`'s bits (glam's order of operations),
    /// for the showcase's vertices and awkward positions, on every instruction set.
    #[test]
    fn clip_lanes_equals_glam() {
        let scene = crate::Scene::showcase();
        // An oblique camera: every matrix entry non-zero, so each row sums three products.
        let oblique = Mat4::from_cols_array(&[
            1.31, -0.27, 0.43, 0.41, 0.19, 1.77, -0.61, -0.32, -0.73, 0.29, -1.03, -0.87, 0.37,
            -0.11, 2.83, 3.1,
        ]);
        let inputs = showcase_inputs(&scene, oblique);
        let object = &scene.objects[0];
        let mut pts: Vec<Vec3> = object.mesh.positions.iter().take(64).copied().collect();
        pts.extend([
            Vec3::new(1e30, -1e-30, 0.0),
            Vec3::new(f32::NAN, 1.0, 2.0),
            Vec3::new(f32::INFINITY, 0.0, -3.0),
            Vec3::new(-0.0, 1e-38, 7.5),
            Vec3::new(123.456, -654.321, 0.1),
            Vec3::new(0.3, 0.7, -1e7),
            Vec3::new(3.0e38, 3.0e38, 3.0e38),
            Vec3::new(-2.5, 0.0, 1.0),
        ]);
        for group in pts.chunks_exact(LANES) {
            let p = std::array::from_fn(|c| std::array::from_fn(|k| group[k][c]));
            let want: Vec<u32> = group
                .iter()
                .flat_map(|q| (inputs.view_proj * q.extend(1.0)).to_array())
                .map(f32::to_bits)
                .collect();
            let nan = |b: &u32| f32::from_bits(*b).is_nan();
            let same = |got: Vec<u32>| {
                got.len() == want.len()
                    && got
                        .iter()
                        .zip(&want)
                        .all(|(g, w)| g == w || nan(g) && nan(w))
            };
            assert!(
                same(ClipVsScalar(&inputs, p).run(Base)),
                "baseline {group:?}"
            );
            #[cfg(target_arch = "x86_64")]
            if crate::simd::avx2::detected() {
                let got = crate::simd::avx2::run(ClipVsScalar(&inputs, p));
                assert!(same(got), "AVX2 {group:?}");
            }
        }
    }

    /// Gouraud's pair of vertex groups (lit side by side) equals the two groups alone, bit
    /// for bit, on every instruction set.
    #[test]
    fn gouraud_vertex_pair_equals_two_groups() {
        let scene = crate::Scene::showcase();
        let object = &scene.objects[0];
        let inputs = showcase_inputs(
            &scene,
            scene.camera.projection(4.0 / 3.0) * scene.camera.view(),
        );
        let shader = PerVertexShader::new(inputs);
        assert!(
            shader.plan.is_some(),
            "the batch path is what the pair interleaves"
        );
        let n = object.mesh.positions.len() as u32;
        for start in [0, 8, n / 3, n.saturating_sub(16)] {
            let group = |g: u32| std::array::from_fn(|k| (start + 8 * g + k as u32).min(n - 1));
            let idx = [group(0), group(1)];
            let [pair, alone] = PairVsAlone(&shader, idx).run(Base);
            assert_eq!(pair, alone, "baseline, from vertex {start}");
            #[cfg(target_arch = "x86_64")]
            if crate::simd::avx2::detected() {
                let [pair, alone] = crate::simd::avx2::run(PairVsAlone(&shader, idx));
                assert_eq!(pair, alone, "AVX2, from vertex {start}");
            }
        }
    }

    /// Gouraud's vertex groups (lit eight at a time) give `vertex`'s position and colour bit
    /// for bit, on every instruction set.
    #[test]
    fn gouraud_groups_equal_vertex() {
        let scene = crate::Scene::showcase();
        let object = &scene.objects[0];
        let vp = scene.camera.projection(4.0 / 3.0) * scene.camera.view();
        let shader = PerVertexShader::new(showcase_inputs(&scene, vp));
        assert!(shader.plan.is_some(), "the batch path is what groups use");
        let n = object.mesh.positions.len() as u32;
        for start in [0, 8, n / 3, n.saturating_sub(16)] {
            let idx = std::array::from_fn(|k| (start + k as u32).min(n - 1));
            let want: Vec<u32> = idx
                .iter()
                .flat_map(|&i| {
                    let (p, c) = shader.vertex(i);
                    p.to_array().into_iter().chain(c.to_array())
                })
                .map(f32::to_bits)
                .collect();
            assert_eq!(
                GouraudLanes(&shader, idx).run(Base),
                want,
                "baseline, {start}"
            );
            #[cfg(target_arch = "x86_64")]
            if crate::simd::avx2::detected() {
                let got = crate::simd::avx2::run(GouraudLanes(&shader, idx));
                assert_eq!(got, want, "AVX2, from vertex {start}");
            }
        }
    }
}
