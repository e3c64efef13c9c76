//! 2-D projective geometry in homogeneous coordinates: points, lines, conics, and the
//! hierarchy of plane transformations.
//!
//! * A point `(x, y)` is the 3-vector `x = (x, y, 1)`, or any non-zero multiple
//!   `(kx, ky, k)`; `w = 0` gives the points at infinity (directions). A line
//!   `a·x + b·y + c = 0` is `l = (a, b, c)`, again up to a factor.
//! * **Incidence**: `x` lies on `l` iff `l·x = 0`.
//! * The **intersection** of two lines is `l × l'`; the **line through** two points is
//!   `x × x'`. Parallel lines meet at infinity (`w = 0`).
//! * **Duality**: the two statements are the same formula with points and lines swapped,
//!   so every theorem about points and lines has a dual ([`HPoint::dual`],
//!   [`HLine::dual`]).
//! * A **conic** `a·x² + b·xy + c·y² + d·x + e·y + f = 0` is `xᵀ·C·x = 0` with the symmetric
//!   `C = [[a, b/2, d/2], [b/2, c, e/2], [d/2, e/2, f]]`. Five points in general position
//!   determine it ([`Conic::through_five_points`]). Full rank: ellipse (circle), parabola
//!   or hyperbola; rank 2: two lines; rank 1: a repeated line ([`Conic::classify`]).
//!   The **polar** of any point `x` is the line `l = C·x` ([`Conic::polar`]; for a point
//!   of the conic, its tangent), the **pole** of a line `l` the point `C⁻¹·l`
//!   ([`Conic::pole`]; none for a degenerate conic); the **dual conic**
//!   `C* = adj(C) ∝ C⁻¹` contains exactly the tangent lines: `lᵀ·C*·l = 0`.
//! * The plane transformations form a hierarchy ([`Hierarchy2d`]): isometry (3 degrees of
//!   freedom) ⊂ similarity (4) ⊂ affine (6) ⊂ projective (8). Points map as `x' = H·x`,
//!   lines as `l' = H⁻ᵀ·l`, conics as `C' = H⁻ᵀ·C·H⁻¹`.
//!
//! ```
//! use armature_math::projective::{Conic, ConicKind, HLine, HPoint};
//! use glam::Vec2;
//! // The lines x = 1 and y = 2 meet in (1, 2).
//! let p = HLine::new(1.0, 0.0, -1.0).unwrap().intersection(HLine::new(0.0, 1.0, -2.0).unwrap()).unwrap();
//! assert_eq!(p.to_euclidean().unwrap(), Vec2::new(1.0, 2.0));
//! // The unit circle through five of its points, and its tangent at (1, 0): x = 1.
//! let pts = [0.0f32, 1.0, 2.0, 3.0, 4.0].map(|t| Vec2::new(t.cos(), t.sin()));
//! let c = Conic::through_five_points(pts).unwrap();
//! assert_eq!(c.classify(1e-4), ConicKind::Circle);
//! let t = c.tangent_at(HPoint::from_euclidean(Vec2::X).unwrap()).unwrap();
//! assert!(t.same_as(HLine::new(1.0, 0.0, -1.0).unwrap(), 1e-4));
//! assert!(c.dual().is_tangent(t, 1e-4));
//! ```

use glam::{DMat3, DVec3, Mat3, Vec2, Vec3};

use super::classify::{Preserved, classify_2d, det};
use super::error::{MathError, ensure_finite};

fn nonzero(v: Vec3, what: &'static str) -> Result<Vec3, MathError> {
    ensure_finite(what, &v.to_array())?;
    if v.length_squared() == 0.0 {
        return Err(MathError::ZeroHomogeneous { what });
    }
    Ok(v)
}

/// `|a × b| ≤ tol·|a|·|b|` in f64: the same projective element.
fn parallel(a: Vec3, b: Vec3, tol: f32) -> bool {
    let (a, b) = (a.as_dvec3(), b.as_dvec3());
    a.cross(b).length() <= f64::from(tol) * a.length() * b.length()
}

/// The normalised cross product, or `None` when it vanishes (relative to the inputs).
fn join(a: Vec3, b: Vec3) -> Option<Vec3> {
    let (da, db) = (a.as_dvec3(), b.as_dvec3());
    let c = da.cross(db);
    let scale = da.length() * db.length();
    (c.length() > 1e-12 * scale).then(|| (c / c.length()).as_vec3())
}

/// A point of the projective plane, `(x, y, w)` up to a non-zero factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HPoint(Vec3);

/// A line of the projective plane, `(a, b, c)` for `a·x + b·y + c·w = 0`, up to a factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HLine(Vec3);

impl HPoint {
    /// The point `(x, y, w)`.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] for `(0, 0, 0)`; [`MathError::NonFinite`].
    pub fn new(x: f32, y: f32, w: f32) -> Result<Self, MathError> {
        Ok(Self(nonzero(Vec3::new(x, y, w), "point")?))
    }

    /// The Euclidean point `p` as `(p.x, p.y, 1)`.
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for non-finite coordinates.
    pub fn from_euclidean(p: Vec2) -> Result<Self, MathError> {
        Ok(Self(nonzero(p.extend(1.0), "point")?))
    }

    /// The point at infinity in direction `d`, `(d.x, d.y, 0)`.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] for a zero direction; [`MathError::NonFinite`].
    pub fn at_infinity(d: Vec2) -> Result<Self, MathError> {
        Ok(Self(nonzero(d.extend(0.0), "point")?))
    }

    /// The homogeneous coordinates as stored.
    #[must_use]
    pub fn coords(&self) -> Vec3 {
        self.0
    }

    /// Whether `|w| ≤ tol·|(x, y)|`.
    #[must_use]
    pub fn is_at_infinity(&self, tol: f32) -> bool {
        self.0.z.abs() <= tol * self.0.truncate().length()
    }

    /// `(x/w, y/w)`.
    ///
    /// # Errors
    /// [`MathError::PointAtInfinity`] when `w` is zero (or so small that the division
    /// overflows).
    pub fn to_euclidean(&self) -> Result<Vec2, MathError> {
        let p = self.0.truncate() / self.0.z;
        if self.0.z == 0.0 || !p.is_finite() {
            return Err(MathError::PointAtInfinity {
                coords: self.0.to_array(),
            });
        }
        Ok(p)
    }

    /// Incidence `l·x = 0`, tested as `|l·x| ≤ tol·|l|·|x|`.
    #[must_use]
    pub fn lies_on(&self, l: HLine, tol: f32) -> bool {
        let (x, l) = (self.0.as_dvec3(), l.0.as_dvec3());
        x.dot(l).abs() <= f64::from(tol) * x.length() * l.length()
    }

    /// The line through `self` and `other`: `x × x'`.
    ///
    /// # Errors
    /// [`MathError::Coincident`] when the points are the same projective point.
    pub fn line_to(&self, other: HPoint) -> Result<HLine, MathError> {
        join(self.0, other.0)
            .map(HLine)
            .ok_or(MathError::Coincident {
                what: "points",
                result: "line",
            })
    }

    /// The dual line: the same three numbers read as a line.
    #[must_use]
    pub fn dual(&self) -> HLine {
        HLine(self.0)
    }

    /// Whether both are the same projective point (`x × x' ≈ 0`, relative `tol`).
    #[must_use]
    pub fn same_as(&self, other: HPoint, tol: f32) -> bool {
        parallel(self.0, other.0, tol)
    }

    /// `H·x`.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] when `H` maps the point to zero (singular `H`).
    pub fn transform(&self, h: Mat3) -> Result<HPoint, MathError> {
        Ok(HPoint(nonzero(h * self.0, "point")?))
    }
}

impl HLine {
    /// The line `a·x + b·y + c = 0`.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] for `(0, 0, 0)`; [`MathError::NonFinite`].
    pub fn new(a: f32, b: f32, c: f32) -> Result<Self, MathError> {
        Ok(Self(nonzero(Vec3::new(a, b, c), "line")?))
    }

    /// The line at infinity `(0, 0, 1)`, on which all points at infinity lie.
    pub const AT_INFINITY: HLine = HLine(Vec3::Z);

    /// The line through the Euclidean points `p` and `q`.
    ///
    /// # Errors
    /// [`MathError::Coincident`] for equal points; [`MathError::NonFinite`].
    pub fn through(p: Vec2, q: Vec2) -> Result<Self, MathError> {
        HPoint::from_euclidean(p)?.line_to(HPoint::from_euclidean(q)?)
    }

    /// The coordinates `(a, b, c)` as stored.
    #[must_use]
    pub fn coords(&self) -> Vec3 {
        self.0
    }

    /// The intersection `l × l'` (at infinity for parallel lines).
    ///
    /// # Errors
    /// [`MathError::Coincident`] when both are the same line.
    pub fn intersection(&self, other: HLine) -> Result<HPoint, MathError> {
        join(self.0, other.0)
            .map(HPoint)
            .ok_or(MathError::Coincident {
                what: "lines",
                result: "point",
            })
    }

    /// Incidence: whether `p` lies on the line (see [`HPoint::lies_on`]).
    #[must_use]
    pub fn contains(&self, p: HPoint, tol: f32) -> bool {
        p.lies_on(*self, tol)
    }

    /// The dual point: the same three numbers read as a point.
    #[must_use]
    pub fn dual(&self) -> HPoint {
        HPoint(self.0)
    }

    /// Whether both are the same line.
    #[must_use]
    pub fn same_as(&self, other: HLine, tol: f32) -> bool {
        parallel(self.0, other.0, tol)
    }

    /// `H⁻ᵀ·l`, the image of the line under the point map `x ↦ H·x`.
    ///
    /// # Errors
    /// [`MathError::SingularMatrix`] for a singular `H`.
    pub fn transform(&self, h: Mat3) -> Result<HLine, MathError> {
        let inv_t = inverse(h)?.transpose();
        Ok(HLine(nonzero(
            (inv_t * self.0.as_dvec3()).as_vec3(),
            "line",
        )?))
    }
}

fn inverse(h: Mat3) -> Result<DMat3, MathError> {
    let d = h.as_dmat3();
    let det = d.determinant();
    let scale = d.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt();
    if !det.is_finite() || det.abs() <= 1e-12 * scale.powi(3) {
        return Err(MathError::SingularMatrix {
            determinant: det as f32,
        });
    }
    Ok(d.inverse())
}

/// The cross ratio `(A, B; C, D) = ([A,C]·[B,D]) / ([B,C]·[A,D])` of four collinear
/// points, where `[X,Y]` is the signed length `(X × Y)·l` along their line `l`. A
/// projective invariant (independent of the homogeneous scale of each point). For
/// Euclidean points on the x axis at `a, b, c, d` it is `((c−a)(d−b))/((c−b)(d−a))`.
///
/// # Errors
/// [`MathError::NotCollinear`] when the points are not collinear within `tol`, or when
/// `B = C` or `A = D` (the ratio is infinite) or all points coincide.
pub fn cross_ratio(a: HPoint, b: HPoint, c: HPoint, d: HPoint, tol: f32) -> Result<f32, MathError> {
    let pts = [a, b, c, d];
    let line = pts
        .iter()
        .enumerate()
        .flat_map(|(i, p)| pts[i + 1..].iter().map(move |q| (p, q)))
        .find_map(|(p, q)| p.line_to(*q).ok())
        .ok_or(MathError::NotCollinear("all four points coincide"))?;
    if !pts.iter().all(|p| p.lies_on(line, tol)) {
        return Err(MathError::NotCollinear("the four points are not collinear"));
    }
    let l = line.0.as_dvec3();
    let bracket = |x: HPoint, y: HPoint| x.0.as_dvec3().cross(y.0.as_dvec3()).dot(l);
    let den = bracket(b, c) * bracket(a, d);
    let scale: f64 = pts
        .iter()
        .map(|p| p.0.as_dvec3().length_squared())
        .product();
    if den.abs() <= 1e-12 * scale {
        return Err(MathError::NotCollinear(
            "B = C or A = D: the cross ratio is infinite",
        ));
    }
    Ok((bracket(a, c) * bracket(b, d) / den) as f32)
}

/// What kind of curve a [`Conic`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConicKind {
    /// A real ellipse that is not a circle.
    Ellipse,
    /// A circle (`a = c`, `b = 0`).
    Circle,
    /// A parabola (tangent to the line at infinity).
    Parabola,
    /// A hyperbola (meets the line at infinity twice).
    Hyperbola,
    /// Full rank without real points, e.g. `x² + y² + 1 = 0`.
    ImaginaryEllipse,
    /// Rank 2, two real lines (crossing, or parallel when they meet at infinity).
    TwoLines,
    /// Rank 2, two complex-conjugate lines: a single real point (`x² + y² = 0`) or none.
    ImaginaryLines,
    /// Rank 1, one line counted twice (`(ax + by + c)² = 0`).
    RepeatedLine,
}

impl ConicKind {
    /// Whether the matrix of a conic of this kind is singular (rank 2 or 1): line pairs and
    /// the repeated line.
    #[must_use]
    pub fn is_degenerate(self) -> bool {
        matches!(
            self,
            ConicKind::TwoLines | ConicKind::ImaginaryLines | ConicKind::RepeatedLine
        )
    }
}

/// A conic `xᵀ·C·x = 0` with a symmetric `C` (up to a factor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conic {
    matrix: Mat3,
}

/// A dual (line) conic `lᵀ·C*·l = 0`: the set of tangent lines of a conic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualConic {
    matrix: Mat3,
}

impl Conic {
    /// The conic `a·x² + b·xy + c·y² + d·x + e·y + f = 0`.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] if all coefficients are zero;
    /// [`MathError::NonFinite`].
    pub fn from_coefficients(
        a: f32,
        b: f32,
        c: f32,
        d: f32,
        e: f32,
        f: f32,
    ) -> Result<Self, MathError> {
        ensure_finite("conic coefficient", &[a, b, c, d, e, f])?;
        let m = Mat3::from_cols(
            Vec3::new(a, b / 2.0, d / 2.0),
            Vec3::new(b / 2.0, c, e / 2.0),
            Vec3::new(d / 2.0, e / 2.0, f),
        );
        Self::from_matrix(m)
    }

    /// The conic of the quadratic form `xᵀ·M·x`; only the symmetric part `(M + Mᵀ)/2`
    /// matters and is stored.
    ///
    /// # Errors
    /// [`MathError::ZeroHomogeneous`] for a zero (symmetric part of the) matrix;
    /// [`MathError::NonFinite`].
    pub fn from_matrix(m: Mat3) -> Result<Self, MathError> {
        ensure_finite("conic matrix entry", &m.to_cols_array())?;
        let sym = (m + m.transpose()) * 0.5;
        if sym.to_cols_array().iter().all(|v| *v == 0.0) {
            return Err(MathError::ZeroHomogeneous { what: "conic" });
        }
        Ok(Self { matrix: sym })
    }

    /// The conic through five points, from the 5×6 linear system
    /// `[x², xy, y², x, y, 1]·(a, b, c, d, e, f) = 0`, solved exactly by 5×5 minors (the
    /// generalised cross product) in `f64` after normalising the points (centroid at the
    /// origin, mean distance √2) for conditioning.
    ///
    /// # Errors
    /// [`MathError::DegenerateConicPoints`] when the points do not determine a unique
    /// conic (two coincide, or four are collinear); [`MathError::NonFinite`].
    pub fn through_five_points(points: [Vec2; 5]) -> Result<Self, MathError> {
        for p in &points {
            ensure_finite("point coordinate", &p.to_array())?;
        }
        let pts = points.map(|p| p.as_dvec2());
        let centroid = pts.iter().copied().sum::<glam::DVec2>() / 5.0;
        let mean = pts.iter().map(|p| (*p - centroid).length()).sum::<f64>() / 5.0;
        if mean == 0.0 {
            return Err(MathError::DegenerateConicPoints);
        }
        let s = std::f64::consts::SQRT_2 / mean;
        let rows: Vec<[f64; 6]> = pts
            .iter()
            .map(|p| {
                let q = (*p - centroid) * s;
                [q.x * q.x, q.x * q.y, q.y * q.y, q.x, q.y, 1.0]
            })
            .collect();
        // Null vector: coefficient i = (−1)^i · det(rows without column i).
        let mut coef = [0.0f64; 6];
        for (i, out) in coef.iter_mut().enumerate() {
            let mut m = [[0.0f64; 5]; 5];
            for (r, row) in rows.iter().enumerate() {
                let mut k = 0;
                for (c, v) in row.iter().enumerate() {
                    if c != i {
                        m[r][k] = *v;
                        k += 1;
                    }
                }
            }
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            *out = sign * det(m);
        }
        let row_scale: f64 = rows
            .iter()
            .map(|r| r.iter().map(|v| v * v).sum::<f64>().sqrt())
            .product();
        let norm = coef.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= 1e-9 * row_scale {
            return Err(MathError::DegenerateConicPoints);
        }
        let [a, b, c, d, e, f] = coef.map(|v| v / norm);
        let cn = DMat3::from_cols(
            DVec3::new(a, b / 2.0, d / 2.0),
            DVec3::new(b / 2.0, c, e / 2.0),
            DVec3::new(d / 2.0, e / 2.0, f),
        );
        // Back to the original coordinates: C = Tᵀ·C'·T with T the normalisation.
        let t = DMat3::from_cols(
            DVec3::new(s, 0.0, 0.0),
            DVec3::new(0.0, s, 0.0),
            DVec3::new(-s * centroid.x, -s * centroid.y, 1.0),
        );
        let c = t.transpose() * cn * t;
        let n = c.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt();
        Self::from_matrix((c * (1.0 / n)).as_mat3())
    }

    /// The symmetric matrix `C`.
    #[must_use]
    pub fn matrix(&self) -> Mat3 {
        self.matrix
    }

    /// `[a, b, c, d, e, f]` of `a·x² + b·xy + c·y² + d·x + e·y + f = 0`.
    #[must_use]
    pub fn coefficients(&self) -> [f32; 6] {
        let m = self.matrix;
        [
            m.x_axis.x,
            2.0 * m.y_axis.x,
            m.y_axis.y,
            2.0 * m.z_axis.x,
            2.0 * m.z_axis.y,
            m.z_axis.z,
        ]
    }

    /// `xᵀ·C·x` (0 on the conic; its sign tells the two sides apart).
    #[must_use]
    pub fn evaluate(&self, p: HPoint) -> f32 {
        let x = p.0.as_dvec3();
        x.dot(self.matrix.as_dmat3() * x) as f32
    }

    /// Whether `p` lies on the conic: `|xᵀCx| ≤ tol·|C|·|x|²`.
    #[must_use]
    pub fn contains(&self, p: HPoint, tol: f32) -> bool {
        let x = p.0.as_dvec3();
        let c = self.matrix.as_dmat3();
        x.dot(c * x).abs() <= f64::from(tol) * frob(c) * x.length_squared()
    }

    /// The rank of `C` (1, 2 or 3), consistent with [`Conic::classify`]: 3 for the
    /// non-degenerate kinds, 2 for line pairs, 1 for a repeated line.
    #[must_use]
    pub fn rank(&self, tol: f32) -> usize {
        match self.classify(tol) {
            ConicKind::RepeatedLine => 1,
            ConicKind::TwoLines | ConicKind::ImaginaryLines => 2,
            _ => 3,
        }
    }

    /// Classifies the conic. With `A` the upper-left 2×2 block (the quadratic part) and
    /// `δ = det A = ac − b²/4`: `δ > 0` ellipse (circle when `a = c`, `b = 0`), `δ = 0`
    /// parabola, `δ < 0` hyperbola; degenerate (rank < 3) cases are line pairs or a
    /// repeated line. A conic without quadratic part (`d·x + e·y + f = 0`, `A = 0`) is the
    /// line pair "that line and the line at infinity" (or the line at infinity twice when
    /// only `f ≠ 0`).
    ///
    /// The problem is conditioned before any test: `C` is scaled so that `|A|_F = 1`, and
    /// the conic is moved to its own centre (central conics, `C = [A, 0; 0, f']` with
    /// `f' = f − gᵀA⁻¹g`) or onto its axis (`δ ≈ 0`), none of which changes kind or rank.
    /// So a conic in pixel coordinates far from the origin classifies as the same conic at
    /// the origin does, with the same `tol`: `|δ| ≤ tol` counts as parabolic, and a
    /// constant `|f'| ≤ tol` (a squared semi-axis of at most `tol` coordinate units) as
    /// degenerate.
    #[must_use]
    pub fn classify(&self, tol: f32) -> ConicKind {
        let c = self.matrix.as_dmat3();
        let tol = f64::from(tol);
        let g = glam::DVec2::new(c.z_axis.x, c.z_axis.y); // (d/2, e/2)
        let a_norm = (c.x_axis.x.powi(2) + 2.0 * c.y_axis.x.powi(2) + c.y_axis.y.powi(2)).sqrt();
        if a_norm == 0.0 {
            return if g == glam::DVec2::ZERO {
                ConicKind::RepeatedLine
            } else {
                ConicKind::TwoLines
            };
        }
        // |A|_F = 1 from here on.
        let c = c * (1.0 / a_norm);
        let (a, h, b) = (c.x_axis.x, c.y_axis.x, c.y_axis.y); // A = [[a, h], [h, b]]
        let (g, f) = (glam::DVec2::new(c.z_axis.x, c.z_axis.y), c.z_axis.z);
        let delta = a * b - h * h;
        if delta.abs() > tol {
            classify_central(a, h, b, g, f, delta, tol)
        } else {
            classify_parabolic(a, h, b, g, f, tol)
        }
    }

    /// The polar line `l = C·x` of the point `p` with respect to the conic. For a point on
    /// the conic it is the tangent there ([`Conic::tangent_at`]); for a point outside it
    /// is the line through the two points of contact of the tangents from `p`; the polar
    /// of the centre of a central conic is the line at infinity. [`Conic::pole`] inverts
    /// it.
    ///
    /// # Errors
    /// [`MathError::NoTangent`] when `C·x = 0`: `p` is a singular point of a degenerate
    /// conic (where its two lines cross, or any point of a repeated line).
    pub fn polar(&self, p: HPoint) -> Result<HLine, MathError> {
        let x = p.0.as_dvec3();
        let c = self.matrix.as_dmat3();
        let l = c * x;
        if is_singular_point(c, x) {
            return Err(MathError::NoTangent);
        }
        Ok(HLine((l / l.length()).as_vec3()))
    }

    /// The pole `x = C⁻¹·l` of the line `l`: the point whose [`Conic::polar`] is `l`. The
    /// pole of a tangent is its point of contact; the pole of the line at infinity is the
    /// centre. Computed as `adj(C)·l` (`C⁻¹` up to the factor `det C`), in `f64`, so a
    /// conic far from the origin loses nothing to a small determinant.
    ///
    /// # Errors
    /// [`MathError::DegenerateConic`] when the conic is degenerate ([`Conic::rank`]
    /// below 3 with this `tol`): `C` has no inverse and lines have no pole.
    pub fn pole(&self, l: HLine, tol: f32) -> Result<HPoint, MathError> {
        let kind = self.classify(tol);
        if kind.is_degenerate() {
            return Err(MathError::DegenerateConic { kind });
        }
        let x = adjugate(self.matrix.as_dmat3()) * l.0.as_dvec3();
        // adj(C) is invertible for a rank-3 C, so x ≠ 0.
        Ok(HPoint((x / x.length()).as_vec3()))
    }

    /// The tangent at a point `p` of the conic: its [`Conic::polar`] (the same function,
    /// named for this use; `p` is not checked to lie on the conic).
    ///
    /// # Errors
    /// As [`Conic::polar`].
    pub fn tangent_at(&self, p: HPoint) -> Result<HLine, MathError> {
        self.polar(p)
    }

    /// The dual conic `C* = adj(C)`: `det(C)·C⁻¹`, i.e. `C⁻¹` up to scale (normalised to
    /// unit Frobenius norm), and still defined for singular `C`: for a line pair meeting in
    /// `x₀` it is `x₀·x₀ᵀ` (the lines through `x₀`, counted twice), and for a repeated line
    /// it is the zero matrix, which contains no line (see [`DualConic::is_tangent`]).
    #[must_use]
    pub fn dual(&self) -> DualConic {
        let adj = adjugate(self.matrix.as_dmat3());
        let n = frob(adj);
        let adj = if n > 0.0 { adj * (1.0 / n) } else { adj };
        DualConic {
            matrix: adj.as_mat3(),
        }
    }

    /// The image of the conic under the point map `x ↦ H·x`: `C' = H⁻ᵀ·C·H⁻¹`.
    ///
    /// # Errors
    /// [`MathError::SingularMatrix`] for a singular `H`.
    pub fn transform(&self, h: Mat3) -> Result<Conic, MathError> {
        let inv = inverse(h)?;
        let c = inv.transpose() * self.matrix.as_dmat3() * inv;
        Conic::from_matrix((c * (1.0 / frob(c))).as_mat3())
    }
}

impl DualConic {
    /// The symmetric matrix `C*` (normalised to unit Frobenius norm).
    #[must_use]
    pub fn matrix(&self) -> Mat3 {
        self.matrix
    }

    /// `lᵀ·C*·l` (zero for tangent lines).
    #[must_use]
    pub fn evaluate(&self, l: HLine) -> f32 {
        let v = l.0.as_dvec3();
        v.dot(self.matrix.as_dmat3() * v) as f32
    }

    /// The tangency test `|lᵀ·C*·l| ≤ tol·|C*|·|l|²`.
    ///
    /// For the dual of a line pair (`C* = x₀·x₀ᵀ`) it holds for the lines through the
    /// crossing point `x₀`. The dual of a repeated line is the zero matrix, for which the
    /// test would hold for every line; it is defined as `false` for every line instead: a
    /// repeated line has no tangents (its polars are the line itself or undefined, see
    /// [`Conic::polar`]).
    #[must_use]
    pub fn is_tangent(&self, l: HLine, tol: f32) -> bool {
        if self.is_zero() {
            return false;
        }
        let v = l.0.as_dvec3();
        let c = self.matrix.as_dmat3();
        v.dot(c * v).abs() <= f64::from(tol) * frob(c) * v.length_squared()
    }

    /// Whether `C*` is the zero matrix: the dual of a repeated line (rank 1), which
    /// contains no line.
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.matrix == Mat3::ZERO
    }
}

/// Whether `C·x ≈ 0`. For a finite point the test is conditioned by moving the origin to
/// the point: there `C·x` reads `(A·p + g, xᵀCx)` (half the gradient of the quadratic form
/// and its value) and the conic's matrix `[A, A·p + g; ·, xᵀCx]`, and the point is singular
/// when the former is below `1e-7` of the latter, wherever the point lies. A point at
/// infinity is judged in the given frame: `|C·x| ≤ 1e-7·|C|·|x|`.
fn is_singular_point(c: DMat3, x: DVec3) -> bool {
    if x.z == 0.0 {
        return (c * x).length() <= 1e-7 * frob(c) * x.length();
    }
    let e = x / x.z;
    let l = c * e;
    let (grad2, value) = (l.x * l.x + l.y * l.y, l.dot(e));
    let a2 = c.x_axis.x.powi(2) + 2.0 * c.y_axis.x.powi(2) + c.y_axis.y.powi(2);
    grad2 + value * value <= 1e-14 * (a2 + 2.0 * grad2 + value * value)
}

/// `adj(C) = cofactor(C)ᵀ = det(C)·C⁻¹`.
fn adjugate(c: DMat3) -> DMat3 {
    let (a, b, cc) = (c.x_axis, c.y_axis, c.z_axis);
    DMat3::from_cols(b.cross(cc), cc.cross(a), a.cross(b)).transpose()
}

fn frob(m: DMat3) -> f64 {
    m.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// [`Conic::classify`] for `|δ| > tol` (`|A|_F = 1`, `A = [[a, h], [h, b]]`): moved to its
/// centre `p₀ = −A⁻¹g` the conic reads `xᵀAx + f' = 0` with `f' = f + g·p₀`.
fn classify_central(
    a: f64,
    h: f64,
    b: f64,
    g: glam::DVec2,
    f: f64,
    delta: f64,
    tol: f64,
) -> ConicKind {
    let centre = -glam::DVec2::new(b * g.x - h * g.y, a * g.y - h * g.x) / delta;
    let f_c = f + g.dot(centre);
    if f_c.abs() <= tol {
        return if delta < 0.0 {
            ConicKind::TwoLines
        } else {
            ConicKind::ImaginaryLines
        };
    }
    if delta < 0.0 {
        return ConicKind::Hyperbola;
    }
    // Ellipse: real iff the constant has the opposite sign of the (definite) A.
    if f_c.signum() == (a + b).signum() {
        return ConicKind::ImaginaryEllipse;
    }
    if (a - b).abs() <= tol && h.abs() <= tol {
        ConicKind::Circle
    } else {
        ConicKind::Ellipse
    }
}

/// [`Conic::classify`] for `|δ| ≤ tol` (`|A|_F = 1`): `A ≈ λ·u·uᵀ`, and in the frame
/// `(u, v = u⊥)` the conic reads `λ·s² + 2(g·u)·s + 2(g·v)·r + f = 0`. Moved along `u` onto
/// its axis (`s ↦ s − g·u/λ`) it is `λ·s² + 2(g·v)·r + f' = 0` with `f' = f − (g·u)²/λ`:
/// a parabola when `g·v ≠ 0`, else the parallel lines `λ·s² + f' = 0`.
fn classify_parabolic(a: f64, h: f64, b: f64, g: glam::DVec2, f: f64, tol: f64) -> ConicKind {
    let lambda = a + b;
    let u = if a.abs() >= b.abs() {
        glam::DVec2::new(a, h)
    } else {
        glam::DVec2::new(h, b)
    }
    .normalize();
    let (gu, gv) = (g.dot(u), g.dot(u.perp()));
    if gv.abs() > tol {
        return ConicKind::Parabola;
    }
    let f_c = f - gu * gu / lambda;
    if f_c.abs() <= tol {
        ConicKind::RepeatedLine
    } else if f_c.signum() != lambda.signum() {
        ConicKind::TwoLines
    } else {
        ConicKind::ImaginaryLines
    }
}

/// The hierarchy of plane transformations (Hartley & Zisserman's): each level keeps what
/// the levels above it keep, and more.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Hierarchy2d {
    /// Rotation, translation, reflection: keeps lengths (3 degrees of freedom).
    Isometry,
    /// Isometry with uniform scale: keeps angles and ratios of lengths (4).
    Similarity,
    /// Keeps parallelism, ratios along a line, ratios of areas (6).
    Affine,
    /// Any invertible homography: keeps collinearity, incidence and the cross ratio (8).
    Projective,
}

impl Hierarchy2d {
    /// The smallest level containing the 2-D homogeneous matrix `h`.
    ///
    /// # Errors
    /// As [`classify_2d`] (singular or non-finite matrices).
    pub fn of(h: Mat3, tol: f32) -> Result<Self, MathError> {
        let c = classify_2d(h, tol)?;
        Ok(if c.preserves.lengths {
            Hierarchy2d::Isometry
        } else if c.preserves.angles {
            Hierarchy2d::Similarity
        } else if c.preserves.parallelism {
            Hierarchy2d::Affine
        } else {
            Hierarchy2d::Projective
        })
    }

    /// Degrees of freedom: 3, 4, 6, 8.
    #[must_use]
    pub fn degrees_of_freedom(self) -> u32 {
        match self {
            Hierarchy2d::Isometry => 3,
            Hierarchy2d::Similarity => 4,
            Hierarchy2d::Affine => 6,
            Hierarchy2d::Projective => 8,
        }
    }

    /// How many point correspondences (in general position) determine a member:
    /// `⌈dof / 2⌉` = 2, 2, 3, 4.
    #[must_use]
    pub fn point_correspondences(self) -> u32 {
        self.degrees_of_freedom().div_ceil(2)
    }

    /// What every member preserves (orientation is not guaranteed at any level, since
    /// each includes reflections).
    #[must_use]
    pub fn preserves(self) -> Preserved {
        let at_most = |level: Hierarchy2d| self <= level;
        Preserved {
            lengths: at_most(Hierarchy2d::Isometry),
            angles: at_most(Hierarchy2d::Similarity),
            length_ratios: at_most(Hierarchy2d::Similarity),
            parallelism: at_most(Hierarchy2d::Affine),
            ratios_along_lines: at_most(Hierarchy2d::Affine),
            collinearity: true,
            cross_ratio: true,
            orientation: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pt(x: f32, y: f32) -> HPoint {
        HPoint::from_euclidean(Vec2::new(x, y)).unwrap()
    }

    #[test]
    fn incidence_join_meet_by_hand() {
        // Line through (0,0) and (1,1): (0,0,1) × (1,1,1) = (−1, 1, 0): −x + y = 0.
        let l = pt(0.0, 0.0).line_to(pt(1.0, 1.0)).unwrap();
        assert!(l.same_as(HLine::new(-1.0, 1.0, 0.0).unwrap(), 1e-6));
        assert!(pt(3.0, 3.0).lies_on(l, 1e-6));
        assert!(!pt(3.0, 2.0).lies_on(l, 1e-3));
        // l·x for (2, 5): −2 + 5 = 3 ≠ 0.
        assert!((l.coords().dot(pt(2.0, 5.0).coords()).abs() * 2f32.sqrt() - 3.0).abs() < 1e-6);
        // y = x meets x + y = 2 in (1, 1).
        let m = HLine::new(1.0, 1.0, -2.0).unwrap();
        assert!(
            l.intersection(m)
                .unwrap()
                .to_euclidean()
                .unwrap()
                .abs_diff_eq(Vec2::ONE, 1e-6)
        );
        // Parallel lines meet at infinity, in their direction.
        let p = HLine::new(1.0, -1.0, 0.0)
            .unwrap()
            .intersection(HLine::new(1.0, -1.0, 5.0).unwrap())
            .unwrap();
        assert!(p.is_at_infinity(1e-6));
        assert!(p.same_as(HPoint::at_infinity(Vec2::ONE).unwrap(), 1e-6));
        assert!(p.lies_on(HLine::AT_INFINITY, 1e-6));
        assert!(matches!(
            p.to_euclidean(),
            Err(MathError::PointAtInfinity { .. })
        ));
        // Errors.
        assert!(matches!(
            pt(1.0, 2.0).line_to(HPoint::new(2.0, 4.0, 2.0).unwrap()),
            Err(MathError::Coincident { .. })
        ));
        assert!(matches!(
            m.intersection(HLine::new(-2.0, -2.0, 4.0).unwrap()),
            Err(MathError::Coincident { .. })
        ));
        assert!(matches!(
            HPoint::new(0.0, 0.0, 0.0),
            Err(MathError::ZeroHomogeneous { .. })
        ));
        assert!(HLine::new(f32::NAN, 0.0, 1.0).is_err());
        assert!(HLine::through(Vec2::ONE, Vec2::ONE).is_err());
    }

    #[test]
    fn duality() {
        // The same cross product: join of two points = meet of the dual lines, dualised.
        let (p, q) = (pt(1.0, 2.0), pt(-3.0, 0.5));
        let joined = p.line_to(q).unwrap();
        let met = p.dual().intersection(q.dual()).unwrap();
        assert!(joined.dual().same_as(met, 1e-6));
        // Dual of incidence: p on l ⇔ l* on p*.
        assert!(pt(1.0, 1.0).lies_on(HLine::new(1.0, 1.0, -2.0).unwrap(), 1e-6));
        assert!(
            HLine::new(1.0, 1.0, -2.0)
                .unwrap()
                .dual()
                .lies_on(pt(1.0, 1.0).dual(), 1e-6)
        );
    }

    #[test]
    fn conic_matrix_and_coefficients() {
        // x² + 2xy + 3y² + 4x + 5y + 6.
        let c = Conic::from_coefficients(1.0, 2.0, 3.0, 4.0, 5.0, 6.0).unwrap();
        let expected = Mat3::from_cols(
            Vec3::new(1.0, 1.0, 2.0),
            Vec3::new(1.0, 3.0, 2.5),
            Vec3::new(2.0, 2.5, 6.0),
        );
        assert_eq!(c.matrix(), expected);
        assert_eq!(c.coefficients(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // At (1, 1): 1 + 2 + 3 + 4 + 5 + 6 = 21.
        assert_eq!(c.evaluate(pt(1.0, 1.0)), 21.0);
        // Non-symmetric input is symmetrised.
        let m = Mat3::from_cols(
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
        );
        let s = Conic::from_matrix(m).unwrap();
        assert_eq!(s.matrix().y_axis.x, 1.0);
        assert!(matches!(
            Conic::from_coefficients(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Err(MathError::ZeroHomogeneous { .. })
        ));
        assert!(Conic::from_matrix(Mat3::from_cols(Vec3::Y, -Vec3::X, Vec3::ZERO)).is_err());
    }

    #[test]
    fn classification() {
        let k = |a, b, c, d, e, f| {
            Conic::from_coefficients(a, b, c, d, e, f)
                .unwrap()
                .classify(1e-6)
        };
        assert_eq!(k(1.0, 0.0, 1.0, 0.0, 0.0, -1.0), ConicKind::Circle);
        assert_eq!(k(1.0, 0.0, 4.0, 0.0, 0.0, -1.0), ConicKind::Ellipse);
        assert_eq!(k(2.0, 1.0, 2.0, 0.0, 0.0, -1.0), ConicKind::Ellipse); // rotated
        assert_eq!(k(1.0, 0.0, -1.0, 0.0, 0.0, -1.0), ConicKind::Hyperbola);
        assert_eq!(k(0.0, 1.0, 0.0, 0.0, 0.0, -1.0), ConicKind::Hyperbola); // xy = 1
        assert_eq!(k(1.0, 0.0, 0.0, 0.0, -1.0, 0.0), ConicKind::Parabola); // y = x²
        assert_eq!(k(1.0, 0.0, 1.0, 0.0, 0.0, 1.0), ConicKind::ImaginaryEllipse);
        assert_eq!(k(1.0, 0.0, -1.0, 0.0, 0.0, 0.0), ConicKind::TwoLines); // y = ±x
        assert_eq!(k(1.0, 0.0, 0.0, 0.0, 0.0, -1.0), ConicKind::TwoLines); // x = ±1
        assert_eq!(k(1.0, 0.0, 1.0, 0.0, 0.0, 0.0), ConicKind::ImaginaryLines); // the origin
        assert_eq!(k(1.0, 2.0, 1.0, 0.0, 0.0, 0.0), ConicKind::RepeatedLine); // (x + y)²
        assert_eq!(k(1.0, 0.0, 0.0, 0.0, 0.0, 1.0), ConicKind::ImaginaryLines); // x² = −1
        assert_eq!(k(0.0, 0.0, 0.0, 1.0, 1.0, 1.0), ConicKind::TwoLines); // a line and ∞
        // Ranks.
        let r = |a, b, c, d, e, f| {
            Conic::from_coefficients(a, b, c, d, e, f)
                .unwrap()
                .rank(1e-6)
        };
        assert_eq!(r(1.0, 0.0, 1.0, 0.0, 0.0, -1.0), 3);
        assert_eq!(r(1.0, 0.0, -1.0, 0.0, 0.0, 0.0), 2);
        assert_eq!(r(1.0, 2.0, 1.0, 0.0, 0.0, 0.0), 1);
        // The sign of C does not matter.
        assert_eq!(k(-1.0, 0.0, -1.0, 0.0, 0.0, 1.0), ConicKind::Circle);
    }

    /// The issue's cases: conics in pixel coordinates, far from the origin.
    #[test]
    fn classification_far_from_the_origin() {
        let k = |a, b, c, d, e, f| {
            Conic::from_coefficients(a, b, c, d, e, f)
                .unwrap()
                .classify(1e-6)
        };
        // (x−800)² + (y−600)² = 25: x² + y² − 1600x − 1200y + 999975 (exact in f32).
        assert_eq!(
            k(1.0, 0.0, 1.0, -1600.0, -1200.0, 999_975.0),
            ConicKind::Circle
        );
        // (x−1000)² + y² = 25.
        assert_eq!(k(1.0, 0.0, 1.0, -2000.0, 0.0, 999_975.0), ConicKind::Circle);
        // (x−800)(y−600) = 1: xy − 600x − 800y + 479999.
        assert_eq!(
            k(0.0, 1.0, 0.0, -600.0, -800.0, 479_999.0),
            ConicKind::Hyperbola
        );
        // y − 600 = (x−800)²/10: x² − 1600x − 10y + 646000.
        assert_eq!(
            k(1.0, 0.0, 0.0, -1600.0, -10.0, 646_000.0),
            ConicKind::Parabola
        );
        // Degenerate conics far away stay degenerate: (x−800)² − (y−600)² = 0 and
        // (x−800)² = 0.
        assert_eq!(
            k(1.0, 0.0, -1.0, -1600.0, 1200.0, 280_000.0),
            ConicKind::TwoLines
        );
        assert_eq!(
            k(1.0, 0.0, 0.0, -1600.0, 0.0, 640_000.0),
            ConicKind::RepeatedLine
        );
        assert_eq!(
            k(1.0, 0.0, 1.0, -1600.0, -1200.0, 1_000_025.0),
            ConicKind::ImaginaryEllipse
        );
        // Five points of the circle (x−800)² + (y−600)² = 25.
        let pts = [0.3f32, 1.2, 2.0, 3.5, 5.0]
            .map(|t| Vec2::new(800.0 + 5.0 * t.cos(), 600.0 + 5.0 * t.sin()));
        let c = Conic::through_five_points(pts).unwrap();
        assert_eq!(c.classify(1e-4), ConicKind::Circle);
        assert!(c.contains(pt(805.0, 600.0), 1e-6), "{:?}", c.coefficients());
    }

    #[test]
    fn five_points() {
        // Ellipse x²/4 + y² = 1 through five of its points.
        let pts = [0.3f32, 1.2, 2.0, 3.5, 5.0].map(|t| Vec2::new(2.0 * t.cos(), t.sin()));
        let c = Conic::through_five_points(pts).unwrap();
        assert_eq!(c.classify(1e-4), ConicKind::Ellipse);
        let [a, b, cc, d, e, f] = c.coefficients();
        // Proportional to (1/4, 0, 1, 0, 0, −1).
        let k = cc;
        for (got, want) in [a, b, cc, d, e, f]
            .iter()
            .zip([0.25, 0.0, 1.0, 0.0, 0.0, -1.0])
        {
            assert!((got / k - want).abs() < 1e-4, "{:?}", c.coefficients());
        }
        assert!(c.contains(pt(0.0, 1.0), 1e-5) && c.contains(pt(-2.0, 0.0), 1e-5));
        // Hyperbola xy = 1, far from the origin (normalisation matters).
        let h = Conic::through_five_points(
            [0.5f32, 1.0, 2.0, -1.0, 4.0].map(|x| Vec2::new(x + 100.0, 1.0 / x + 100.0)),
        );
        assert_eq!(h.unwrap().classify(1e-4), ConicKind::Hyperbola);
        // Three collinear points: a unique (degenerate) line pair.
        let pair = Conic::through_five_points([
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 2.0),
        ])
        .unwrap();
        assert_eq!(pair.classify(1e-4), ConicKind::TwoLines);
        // Four collinear points or a repeated point: not unique.
        let four = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(3.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(matches!(
            Conic::through_five_points(four),
            Err(MathError::DegenerateConicPoints)
        ));
        let twice = [
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(-1.0, 0.0),
            Vec2::new(0.0, -1.0),
        ];
        assert!(Conic::through_five_points(twice).is_err());
        assert!(Conic::through_five_points([Vec2::ZERO; 5]).is_err());
        assert!(Conic::through_five_points([Vec2::NAN; 5]).is_err());
    }

    #[test]
    fn tangents_and_dual() {
        let circle = Conic::from_coefficients(1.0, 0.0, 1.0, 0.0, 0.0, -1.0).unwrap();
        // Tangent at (1, 0) is x = 1; at (0.6, 0.8) it is 0.6x + 0.8y = 1.
        assert!(
            circle
                .tangent_at(pt(1.0, 0.0))
                .unwrap()
                .same_as(HLine::new(1.0, 0.0, -1.0).unwrap(), 1e-6)
        );
        let t = circle.tangent_at(pt(0.6, 0.8)).unwrap();
        assert!(t.same_as(HLine::new(0.6, 0.8, -1.0).unwrap(), 1e-6));
        let dual = circle.dual();
        // C* ∝ C⁻¹ = diag(1, 1, −1); normalised by its Frobenius norm √3, up to sign.
        let m = dual.matrix();
        assert!((m.x_axis.x.abs() - 1.0 / 3f32.sqrt()).abs() < 1e-6);
        assert!((m.z_axis.z + m.x_axis.x).abs() < 1e-6);
        assert!(dual.is_tangent(t, 1e-6));
        assert!(!dual.is_tangent(HLine::new(1.0, 0.0, 0.0).unwrap(), 1e-3)); // through the centre
        assert!(!dual.is_tangent(HLine::new(1.0, 0.0, -2.0).unwrap(), 1e-3)); // misses
        // Degenerate: the crossing point of y = ±x has no tangent.
        let pair = Conic::from_coefficients(1.0, 0.0, -1.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(pair.tangent_at(pt(0.0, 0.0)), Err(MathError::NoTangent));
        // Elsewhere on the pair, the "tangent" is the line itself.
        assert!(
            pair.tangent_at(pt(2.0, 2.0))
                .unwrap()
                .same_as(HLine::new(1.0, -1.0, 0.0).unwrap(), 1e-6)
        );
    }

    #[test]
    fn pole_and_polar_by_hand() {
        let circle = Conic::from_coefficients(1.0, 0.0, 1.0, 0.0, 0.0, -1.0).unwrap();
        // Polar of (2, 0): C·(2, 0, 1) = (2, 0, −1), the line x = ½ through the points of
        // contact (½, ±√3/2) of the two tangents from (2, 0).
        let polar = circle.polar(pt(2.0, 0.0)).unwrap();
        assert!(polar.same_as(HLine::new(1.0, 0.0, -0.5).unwrap(), 1e-6));
        let contact = pt(0.5, 3f32.sqrt() / 2.0);
        assert!(contact.lies_on(polar, 1e-6) && circle.contains(contact, 1e-6));
        // And back: the pole of x = ½ is (2, 0).
        let pole = circle.pole(polar, 1e-6).unwrap();
        assert!(pole.same_as(pt(2.0, 0.0), 1e-6), "{pole:?}");
        // tangent_at is the polar of a point on the conic.
        assert_eq!(circle.tangent_at(pt(0.6, 0.8)), circle.polar(pt(0.6, 0.8)));
        // Far from the origin: (x−800)² + (y−600)² = 25. The pole of the line at infinity is
        // the centre, the polar of the centre the line at infinity, the pole of the tangent
        // x = 805 its point of contact (805, 600).
        let far = Conic::from_coefficients(1.0, 0.0, 1.0, -1600.0, -1200.0, 999_975.0).unwrap();
        let infinity = HLine::new(0.0, 0.0, 1.0).unwrap();
        assert!(
            far.pole(infinity, 1e-6)
                .unwrap()
                .same_as(pt(800.0, 600.0), 1e-7)
        );
        assert!(far.polar(pt(800.0, 600.0)).unwrap().same_as(infinity, 1e-7));
        let tangent = HLine::new(1.0, 0.0, -805.0).unwrap();
        assert!(
            far.pole(tangent, 1e-6)
                .unwrap()
                .same_as(pt(805.0, 600.0), 1e-7)
        );
        // Degenerate conics have no poles.
        let pair = Conic::from_coefficients(1.0, 0.0, -1.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(
            pair.pole(tangent, 1e-6),
            Err(MathError::DegenerateConic {
                kind: ConicKind::TwoLines
            })
        );
        assert!(
            pair.pole(tangent, 1e-6)
                .unwrap_err()
                .to_string()
                .contains("TwoLines")
        );
    }

    #[test]
    fn degenerate_duals_have_defined_tangents() {
        // (x + y)² = 0: the dual is the zero matrix, and no line counts as tangent (not
        // every line, as |lᵀ·0·l| ≤ 0 would say).
        let repeated = Conic::from_coefficients(1.0, 2.0, 1.0, 0.0, 0.0, 0.0).unwrap();
        let dual = repeated.dual();
        assert!(dual.is_zero());
        for l in [(1.0, 1.0, 0.0), (1.0, 0.0, -1.0), (0.0, 0.0, 1.0)] {
            assert!(!dual.is_tangent(HLine::new(l.0, l.1, l.2).unwrap(), 1e-3));
        }
        // Its polars: the line itself from a point off it, none from a point on it.
        assert!(
            repeated
                .polar(pt(1.0, 0.0))
                .unwrap()
                .same_as(HLine::new(1.0, 1.0, 0.0).unwrap(), 1e-6)
        );
        assert_eq!(repeated.polar(pt(1.0, -1.0)), Err(MathError::NoTangent));
        // y = ±x: the dual is e₃·e₃ᵀ (the crossing point (0, 0) twice), so exactly the lines
        // through the origin are "tangent".
        let pair = Conic::from_coefficients(1.0, 0.0, -1.0, 0.0, 0.0, 0.0).unwrap();
        let dual = pair.dual();
        assert!(!dual.is_zero());
        assert!(
            dual.matrix()
                .abs_diff_eq(Mat3::from_diagonal(Vec3::new(0.0, 0.0, -1.0)), 1e-7)
        );
        assert!(dual.is_tangent(HLine::new(1.0, 2.0, 0.0).unwrap(), 1e-6));
        assert!(!dual.is_tangent(HLine::new(1.0, 0.0, -1.0).unwrap(), 1e-3));
        // A circle's dual is never zero.
        assert!(
            !Conic::from_coefficients(1.0, 0.0, 1.0, 0.0, 0.0, -1.0)
                .unwrap()
                .dual()
                .is_zero()
        );
    }

    #[test]
    fn cross_ratio_by_hand() {
        // Points 0, 1, 2, 3 on the x axis: ((2−0)(3−1))/((2−1)(3−0)) = 4/3.
        let [a, b, c, d] = [0.0, 1.0, 2.0, 3.0].map(|x| pt(x, 0.0));
        assert!((cross_ratio(a, b, c, d, 1e-6).unwrap() - 4.0 / 3.0).abs() < 1e-6);
        // Scaling the homogeneous coordinates changes nothing.
        let b2 = HPoint::new(-5.0, 0.0, -5.0).unwrap();
        assert!((cross_ratio(a, b2, c, d, 1e-6).unwrap() - 4.0 / 3.0).abs() < 1e-6);
        assert!(matches!(
            cross_ratio(a, b, c, pt(3.0, 1.0), 1e-6),
            Err(MathError::NotCollinear(_))
        ));
        assert!(cross_ratio(a, b, b, d, 1e-6).is_err());
    }

    #[test]
    fn hierarchy_2d() {
        let iso = Mat3::from_scale_angle_translation(Vec2::ONE, 0.7, Vec2::new(1.0, 2.0));
        assert_eq!(Hierarchy2d::of(iso, 1e-5).unwrap(), Hierarchy2d::Isometry);
        let mirror = Mat3::from_scale(Vec2::new(1.0, -1.0));
        assert_eq!(
            Hierarchy2d::of(mirror, 1e-5).unwrap(),
            Hierarchy2d::Isometry
        );
        let sim = Mat3::from_scale_angle_translation(Vec2::splat(2.0), 0.7, Vec2::ONE);
        assert_eq!(Hierarchy2d::of(sim, 1e-5).unwrap(), Hierarchy2d::Similarity);
        let aff = Mat3::from_cols(
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(0.2, 2.0, 0.0),
            Vec3::new(3.0, 0.0, 1.0),
        );
        assert_eq!(Hierarchy2d::of(aff, 1e-5).unwrap(), Hierarchy2d::Affine);
        let proj = Mat3::from_cols(Vec3::new(1.0, 0.0, 0.3), Vec3::Y, Vec3::Z);
        assert_eq!(
            Hierarchy2d::of(proj, 1e-5).unwrap(),
            Hierarchy2d::Projective
        );
        assert!(Hierarchy2d::of(Mat3::ZERO, 1e-5).is_err());
        let dofs = [
            Hierarchy2d::Isometry,
            Hierarchy2d::Similarity,
            Hierarchy2d::Affine,
            Hierarchy2d::Projective,
        ]
        .map(Hierarchy2d::degrees_of_freedom);
        assert_eq!(dofs, [3, 4, 6, 8]);
        assert_eq!(Hierarchy2d::Projective.point_correspondences(), 4);
        assert_eq!(Hierarchy2d::Affine.point_correspondences(), 3);
        let p = Hierarchy2d::Similarity.preserves();
        assert!(!p.lengths && p.angles && p.parallelism && p.cross_ratio);
        let p = Hierarchy2d::Projective.preserves();
        assert!(!p.parallelism && p.collinearity && p.cross_ratio);
        // A homography really breaks parallelism: y = 0 stays, y = 1 becomes 0.3x + y = 1,
        // and they meet at (1/0.3, 0).
        let l1 = HLine::new(0.0, 1.0, 0.0).unwrap().transform(proj).unwrap();
        let l2 = HLine::new(0.0, 1.0, -1.0).unwrap().transform(proj).unwrap();
        assert!(l2.same_as(HLine::new(0.3, 1.0, -1.0).unwrap(), 1e-6));
        let x = l1.intersection(l2).unwrap().to_euclidean().unwrap();
        assert!(x.abs_diff_eq(Vec2::new(1.0 / 0.3, 0.0), 1e-5));
        // An affine map keeps them parallel.
        let l1 = HLine::new(1.0, 0.0, 0.0).unwrap().transform(aff).unwrap();
        let l2 = HLine::new(1.0, 0.0, -1.0).unwrap().transform(aff).unwrap();
        assert!(l1.intersection(l2).unwrap().is_at_infinity(1e-5));
    }

    fn arb_h() -> impl Strategy<Value = Mat3> {
        proptest::array::uniform9(-2.0f32..2.0)
            .prop_map(|a| Mat3::from_cols_array(&a))
            .prop_filter("ill-conditioned", |m| m.determinant().abs() > 0.3)
    }

    fn arb_p() -> impl Strategy<Value = Vec2> {
        (-5.0f32..5.0, -5.0f32..5.0).prop_map(|(x, y)| Vec2::new(x, y))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        #[test]
        fn join_and_meet_are_incident(p in arb_p(), q in arb_p(), r in arb_p(), s in arb_p()) {
            prop_assume!((p - q).length() > 0.1 && (r - s).length() > 0.1);
            let l = HLine::through(p, q).unwrap();
            prop_assert!(l.contains(HPoint::from_euclidean(p).unwrap(), 1e-5));
            prop_assert!(l.contains(HPoint::from_euclidean(q).unwrap(), 1e-5));
            let m = HLine::through(r, s).unwrap();
            if let Ok(x) = l.intersection(m) {
                prop_assert!(x.lies_on(l, 1e-5) && x.lies_on(m, 1e-5));
            }
        }

        /// Homographies keep incidence, conics and the cross ratio.
        #[test]
        fn projective_invariants(h in arb_h(), p in arb_p(), q in arb_p(), t in -3.0f32..3.0, u in -3.0f32..3.0) {
            prop_assume!((p - q).length() > 0.5);
            let l = HLine::through(p, q).unwrap();
            let (hp, hq) = (HPoint::from_euclidean(p).unwrap(), HPoint::from_euclidean(q).unwrap());
            let hl = l.transform(h).unwrap();
            prop_assert!(hp.transform(h).unwrap().lies_on(hl, 1e-4));
            prop_assert!(hq.transform(h).unwrap().lies_on(hl, 1e-4));
            // Cross ratio of p, q, p + t(q − p), p + u(q − p).
            prop_assume!((t - 1.0).abs() > 0.1 && u.abs() > 0.1 && (t - u).abs() > 0.1 && t.abs() > 0.1 && (u - 1.0).abs() > 0.1);
            let c = HPoint::from_euclidean(p + (q - p) * t).unwrap();
            let d = HPoint::from_euclidean(p + (q - p) * u).unwrap();
            let before = cross_ratio(hp, hq, c, d, 1e-4).unwrap();
            // By hand with parameters 0, 1, t, u.
            let hand = (t * (u - 1.0)) / ((t - 1.0) * u);
            prop_assert!((before - hand).abs() < 1e-3 * hand.abs().max(1.0));
            let tr = |x: HPoint| x.transform(h).unwrap();
            if let Ok(after) = cross_ratio(tr(hp), tr(hq), tr(c), tr(d), 1e-3) {
                prop_assert!((after - before).abs() < 1e-2 * before.abs().max(1.0), "{before} {after}");
            }
            // A circle's points stay on the transformed conic.
            let circle = Conic::from_coefficients(1.0, 0.0, 1.0, 0.0, 0.0, -1.0).unwrap();
            let on = HPoint::from_euclidean(Vec2::new(t.cos(), t.sin())).unwrap();
            prop_assert!(circle.transform(h).unwrap().contains(tr(on), 1e-4));
        }

        /// Translating a conic by a pixel-scale offset does not change its class. Integer
        /// coefficients and offsets keep the translated conic exact in f32, so any change
        /// would be the classifier's.
        #[test]
        fn translation_keeps_the_class(
            quad in proptest::array::uniform3(-3i32..=3),
            lin in proptest::array::uniform2(-5i32..=5),
            k in -50i32..=50,
            t in proptest::array::uniform2(-1000i32..=1000),
        ) {
            let [p, q, r] = quad.map(|v| v as f32);
            let [g0, g1] = lin.map(|v| v as f32);
            let (k, tx, ty) = (k as f32, t[0] as f32, t[1] as f32);
            prop_assume!(p != 0.0 || q != 0.0 || r != 0.0 || g0 != 0.0 || g1 != 0.0 || k != 0.0);
            // xᵀAx + 2g·x + k at the origin; at offset t: A, g − A·t, tᵀAt − 2g·t + k.
            let here = Conic::from_coefficients(p, 2.0 * q, r, 2.0 * g0, 2.0 * g1, k).unwrap();
            let (at_x, at_y) = (p * tx + q * ty, q * tx + r * ty);
            let moved = Conic::from_coefficients(
                p, 2.0 * q, r,
                2.0 * (g0 - at_x), 2.0 * (g1 - at_y),
                tx * at_x + ty * at_y - 2.0 * (g0 * tx + g1 * ty) + k,
            ).unwrap();
            prop_assert_eq!(here.classify(1e-6), moved.classify(1e-6));
            // The moved conic contains the moved points of the original.
            if let Ok(pole) = here.pole(HLine::new(0.0, 0.0, 1.0).unwrap(), 1e-6) {
                // Central conic: the centre moves with it.
                if let (Ok(c0), Ok(c1)) = (pole.to_euclidean(), moved.pole(HLine::new(0.0, 0.0, 1.0).unwrap(), 1e-6).and_then(|x| x.to_euclidean())) {
                    let want = c0 + Vec2::new(tx, ty);
                    prop_assert!((c1 - want).length() <= 1e-4 * want.length().max(1.0), "{c1} vs {want}");
                }
            }
        }

        /// pole(polar(p)) = p for non-degenerate conics through five points.
        #[test]
        fn pole_inverts_polar(pts in proptest::array::uniform5(arb_p()), x in arb_p()) {
            if let Ok(c) = Conic::through_five_points(pts) {
                prop_assume!(!c.classify(1e-3).is_degenerate());
                let p = HPoint::from_euclidean(x).unwrap();
                if let Ok(l) = c.polar(p) {
                    let back = c.pole(l, 1e-3).unwrap();
                    prop_assert!(back.same_as(p, 1e-2), "{back:?} vs {p:?}");
                }
            }
        }

        /// Five random points: the conic passes through all of them, and its tangent at
        /// each is tangent to the dual conic.
        #[test]
        fn five_point_conic_contains_points(pts in proptest::array::uniform5(arb_p())) {
            if let Ok(c) = Conic::through_five_points(pts) {
                for p in pts {
                    let hp = HPoint::from_euclidean(p).unwrap();
                    prop_assert!(c.contains(hp, 1e-4), "{:?} at {p}", c.coefficients());
                    if c.rank(1e-4) == 3
                        && let Ok(t) = c.tangent_at(hp) {
                            prop_assert!(c.dual().is_tangent(t, 1e-3));
                        }
                }
            }
        }
    }
}
