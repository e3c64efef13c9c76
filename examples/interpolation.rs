//! Compares orientation interpolation methods and writes a PNG plot.
//!
//! Between two orientations 116° apart, samples with
//! `armature::math::angular_velocity`:
//!
//! * first panel: the angular speed (radians per unit `t`) of slerp (constant), nlerp
//!   (faster in the middle), Euler-angle lerp (intrinsic Z-Y-X) and naive matrix lerp (the
//!   rotation part of the interpolated matrix);
//! * second: how far each is from slerp's orientation at the same `t`. nlerp and matrix
//!   lerp stay on the great arc between the two orientations (the example prints their
//!   largest distance from it, ~0) and only run ahead of or behind slerp, meeting it at
//!   `t = ½`; Euler lerp also leaves the arc by tens of degrees (dashed: its distance from
//!   the arc);
//! * third: the naive matrix interpolant is not even a rotation: its determinant drops
//!   below 1 and its orthogonality error `|MᵀM − I|` grows in the middle;
//! * fourth: gimbal lock. A slerp at constant speed whose path passes 6° from pitch 90°:
//!   its intrinsic Z-Y-X Euler angles (yaw and roll) swing through about 170° in a short
//!   stretch of `t`, although the orientation itself moves no faster there.
//!
//! Run: `cargo run --example interpolation [OUTPUT.png]` (default `interpolation.png`).

use armature::math::interpolate::interpolate;
use armature::math::{
    Axis, EulerAngles, EulerOrder, Frame, Interpolation, VelocitySample, angular_velocity,
    nearest_rotation, quat, quat_from_matrix, slerp,
};
use font8x8::legacy::BASIC_LEGACY;
use glam::Quat;
use plotters::coord::Shift;
use plotters::prelude::*;

const WIDTH: u32 = 1200;
const HEIGHT: u32 = 1800;
const SAMPLES: usize = 201;

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;
/// A named, coloured curve of `(t, value)` points, solid or dashed.
struct Curve {
    name: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f32, f32)>,
}

impl Curve {
    fn solid(name: &str, color: RGBColor, points: Vec<(f32, f32)>) -> Self {
        Self {
            name: name.to_owned(),
            color,
            dashed: false,
            points,
        }
    }

    fn dashed(name: &str, color: RGBColor, points: Vec<(f32, f32)>) -> Self {
        Self {
            dashed: true,
            ..Self::solid(name, color, points)
        }
    }
}

/// Draws ASCII text with the 8×8 bitmap font, `scale` pixels per font pixel, top-left at
/// `(x, y)` in pixels. (plotters' own text needs a TrueType font from the system.)
fn text(area: &Area, s: &str, (x, y): (i32, i32), scale: i32, color: &RGBColor) -> Res {
    for (i, ch) in s.chars().enumerate() {
        let glyph = BASIC_LEGACY[(ch as usize) & 0x7f];
        let x0 = x + i as i32 * 8 * scale;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    let px = x0 + col * scale;
                    let py = y + row as i32 * scale;
                    area.draw(&Rectangle::new(
                        [(px, py), (px + scale, py + scale)],
                        color.filled(),
                    ))?;
                }
            }
        }
    }
    Ok(())
}

/// Width in pixels of `s` drawn by [`text`].
fn text_width(s: &str, scale: i32) -> i32 {
    s.len() as i32 * 8 * scale
}

/// One panel: frame, grid, tick labels, curves and legend.
fn panel(
    root: &Area,
    area: &Area,
    title: &str,
    y_range: (f32, f32),
    y_ticks: &[f32],
    curves: &[Curve],
) -> Res {
    let mut chart = ChartBuilder::on(area)
        .margin_left(80)
        .margin_right(30)
        .margin_top(50)
        .margin_bottom(45)
        .build_cartesian_2d(0f32..1f32, y_range.0..y_range.1)?;
    let grid = RGBColor(225, 225, 225);
    for &yt in y_ticks {
        chart.draw_series(LineSeries::new([(0.0, yt), (1.0, yt)], grid))?;
        let (px, py) = chart.backend_coord(&(0.0, yt));
        let label = format!("{yt}");
        text(
            root,
            &label,
            (px - 8 - text_width(&label, 1), py - 4),
            1,
            &BLACK,
        )?;
    }
    for i in 0..=10 {
        let xt = i as f32 / 10.0;
        chart.draw_series(LineSeries::new([(xt, y_range.0), (xt, y_range.1)], grid))?;
        let (px, py) = chart.backend_coord(&(xt, y_range.0));
        let label = format!("{xt:.1}");
        text(
            root,
            &label,
            (px - text_width(&label, 1) / 2, py + 8),
            1,
            &BLACK,
        )?;
    }
    let (x0, y0) = chart.backend_coord(&(0.0, y_range.1));
    let (x1, y1) = chart.backend_coord(&(1.0, y_range.0));
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))?;
    text(root, title, (x0, y0 - 30), 2, &BLACK)?;
    text(root, "t", ((x0 + x1) / 2, y1 + 24), 2, &BLACK)?;
    let legend_width = curves
        .iter()
        .map(|c| text_width(&c.name, 2))
        .max()
        .unwrap_or(0);
    for (i, c) in curves.iter().enumerate() {
        let finite = c.points.iter().copied().filter(|(_, y)| y.is_finite());
        let style = c.color.stroke_width(3);
        if c.dashed {
            chart.draw_series(DashedLineSeries::new(finite, 12, 8, style))?;
        } else {
            chart.draw_series(LineSeries::new(finite, style))?;
        }
        // Legend, top right inside the frame.
        let ly = y0 + 12 + i as i32 * 22;
        let lx = x1 - 60 - legend_width;
        if c.dashed {
            for k in 0..2 {
                let x = lx + k * 18;
                root.draw(&Rectangle::new(
                    [(x, ly + 3), (x + 12, ly + 9)],
                    c.color.filled(),
                ))?;
            }
        } else {
            root.draw(&Rectangle::new(
                [(lx, ly + 3), (lx + 30, ly + 9)],
                c.color.filled(),
            ))?;
        }
        text(root, &c.name, (lx + 40, ly), 2, &BLACK)?;
    }
    Ok(())
}

fn summary(name: &str, s: &[VelocitySample]) {
    let speeds = s.iter().map(|x| x.angular_speed).filter(|v| v.is_finite());
    let (lo, hi) = speeds.fold((f32::MAX, f32::MIN), |(l, h), v| (l.min(v), h.max(v)));
    let det = s.iter().map(|x| x.determinant).fold(f32::MAX, f32::min);
    let orth = s.iter().map(|x| x.orthogonality_error).fold(0.0, f32::max);
    println!(
        "{name:<16} speed {lo:6.3} .. {hi:6.3} rad/t   speed at t=0 {:6.3}, t=0.5 {:6.3}   min det {det:6.3}   max |MtM-I| {orth:6.3}",
        s[0].angular_speed,
        s[s.len() / 2].angular_speed
    );
}

/// How far (rotation angle, radians) the orientation `q` is from the great arc through
/// `a` and `b`: twice the 4-D angle between `q` and its projection onto span{a, b}.
fn off_arc(a: Quat, b: Quat, q: Quat) -> f32 {
    let (a, b, q) = (a.as_dquat(), b.as_dquat(), q.as_dquat());
    let b = if a.dot(b) < 0.0 { -b } else { b };
    // Orthonormal basis of the plane of the arc.
    let e1 = a;
    let e2 = (b - e1 * e1.dot(b)).normalize();
    let q = if q.dot(e1) < 0.0 { -q } else { q };
    let p = e1 * q.dot(e1) + e2 * q.dot(e2);
    (2.0 * (q - p).length().atan2(p.length())) as f32
}

/// The orientation reached by `method` at `t` (the nearest rotation for matrix lerp).
fn orientation(method: Interpolation, a: Quat, b: Quat, t: f32) -> Res<Option<Quat>> {
    let m = interpolate(method, a, b, t)?;
    Ok(nearest_rotation(m)
        .ok()
        .and_then(|r| quat_from_matrix(r, 1e-3).ok()))
}

/// The intrinsic Z-Y-X Euler angles (degrees) along a slerp that passes 6° from gimbal
/// lock: `Rz(−150°)·Rx(6°)·Ry(θ)·Rx(−100°)` with `θ` from 40° to 140°, whose pitch peaks
/// at 84°. (The outer factors only offset yaw and roll, so the three curves separate.)
fn gimbal_curves(zyx: EulerOrder) -> Res<Vec<Curve>> {
    let deg = |d: f32| d.to_radians();
    let lead = Quat::from_rotation_z(deg(-150.0)) * Quat::from_rotation_x(deg(6.0));
    let trail = Quat::from_rotation_x(deg(-100.0));
    let a = lead * Quat::from_rotation_y(deg(40.0)) * trail;
    let b = lead * Quat::from_rotation_y(deg(140.0)) * trail;
    let names = ["yaw (Z)", "pitch (Y)", "roll (X)"];
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ];
    let mut points = [Vec::new(), Vec::new(), Vec::new()];
    let mut max_pitch = f32::MIN;
    for i in 0..SAMPLES {
        let t = i as f32 / (SAMPLES - 1) as f32;
        let e = EulerAngles::from_quat(slerp(a, b, t)?, zyx)?.to_degrees();
        max_pitch = max_pitch.max(e[1]);
        for (k, pts) in points.iter_mut().enumerate() {
            pts.push((t, e[k]));
        }
    }
    let speed = angular_velocity(Interpolation::Slerp, a, b, 3)?[1].angular_speed;
    println!(
        "gimbal-lock slerp: {:.1} deg/t throughout, pitch peaks at {max_pitch:.1} deg",
        speed.to_degrees()
    );
    Ok(points
        .into_iter()
        .zip(names.iter().zip(colors))
        .map(|(p, (name, color))| Curve::solid(name, color, p))
        .collect())
}

fn main() -> Res {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "interpolation.png".to_owned());
    let zyx = EulerOrder::new(Axis::Z, Axis::Y, Axis::X, Frame::Intrinsic)?;
    // Two orientations 116° apart, given as intrinsic Z-Y-X Euler angles in degrees.
    let a = EulerAngles::from_degrees(zyx, [-60.0, 70.0, 20.0])?.to_quat();
    let b = EulerAngles::from_degrees(zyx, [80.0, -10.0, 120.0])?.to_quat();
    let total = quat::angle_between(a, b);
    println!(
        "from ZYX (-60, 70, 20) deg to ZYX (80, -10, 120) deg: {:.1} deg apart",
        total.to_degrees()
    );

    let methods = [
        ("slerp", Interpolation::Slerp, RGBColor(31, 119, 180)),
        ("nlerp", Interpolation::Nlerp, RGBColor(44, 160, 44)),
        (
            "Euler ZYX lerp",
            Interpolation::EulerLerp(zyx),
            RGBColor(148, 103, 189),
        ),
        (
            "matrix lerp",
            Interpolation::MatrixLerp,
            RGBColor(214, 39, 40),
        ),
    ];
    let mut speed_curves = Vec::new();
    let mut from_slerp = Vec::new();
    let mut off_arc_curves = Vec::new();
    let mut matrix_samples = Vec::new();
    let mut slerp_samples = Vec::new();
    for (name, method, color) in methods {
        let s = angular_velocity(method, a, b, SAMPLES)?;
        summary(name, &s);
        speed_curves.push(Curve::solid(
            name,
            color,
            s.iter().map(|x| (x.t, x.angular_speed)).collect(),
        ));
        let (mut to_slerp, mut off) = (Vec::new(), Vec::new());
        for x in &s {
            if let Some(q) = orientation(method, a, b, x.t)? {
                let reference = slerp(a, b, x.t)?;
                to_slerp.push((x.t, quat::angle_between(q, reference).to_degrees()));
                off.push((x.t, off_arc(a, b, q).to_degrees()));
            }
        }
        let farthest = off.iter().map(|(_, d)| *d).fold(0.0f32, f32::max);
        println!("{name:<16} farthest from the great arc: {farthest:.4} deg");
        match method {
            // 0 by definition: drawn as the baseline.
            Interpolation::Slerp => from_slerp.push(Curve::solid("slerp", color, to_slerp)),
            // Off the arc by tens of degrees: dashed, in the same colour.
            Interpolation::EulerLerp(_) => {
                from_slerp.push(Curve::solid(name, color, to_slerp));
                off_arc_curves.push(Curve::dashed(&format!("{name}: off arc"), color, off));
            }
            // On the arc (off-arc distance 0, not drawn): only ahead of or behind slerp.
            _ => from_slerp.push(Curve::solid(name, color, to_slerp)),
        }
        match method {
            Interpolation::MatrixLerp => matrix_samples = s,
            Interpolation::Slerp => slerp_samples = s,
            _ => {}
        }
    }
    let max_of = |curves: &[Curve]| {
        curves
            .iter()
            .flat_map(|c| c.points.iter().map(|(_, y)| *y))
            .filter(|v| v.is_finite())
            .fold(0.0f32, f32::max)
    };
    let speed_top = (max_of(&speed_curves) * 1.4).ceil();
    let mut distance_curves = from_slerp;
    distance_curves.extend(off_arc_curves);
    let arc_top = (max_of(&distance_curves) / 5.0 * 1.6).ceil() * 5.0;

    let root = BitMapBackend::new(&path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((4, 1));
    let ticks: Vec<f32> = (0..=speed_top as i32).map(|v| v as f32).collect();
    let title = format!(
        "angular speed (rad per unit t), {:.0} deg apart",
        total.to_degrees()
    );
    panel(
        &root,
        &panels[0],
        &title,
        (0.0, speed_top),
        &ticks,
        &speed_curves,
    )?;
    let ticks: Vec<f32> = (0..=(arc_top / 10.0) as i32)
        .map(|v| v as f32 * 10.0)
        .collect();
    panel(
        &root,
        &panels[1],
        "deg from slerp at the same t (dashed: off the great arc)",
        (-3.0, arc_top),
        &ticks,
        &distance_curves,
    )?;
    let det_curves = [
        Curve::solid(
            "slerp det",
            RGBColor(31, 119, 180),
            slerp_samples.iter().map(|x| (x.t, x.determinant)).collect(),
        ),
        Curve::solid(
            "matrix det",
            RGBColor(214, 39, 40),
            matrix_samples
                .iter()
                .map(|x| (x.t, x.determinant))
                .collect(),
        ),
        Curve::solid(
            "matrix |MtM-I|",
            RGBColor(255, 127, 14),
            matrix_samples
                .iter()
                .map(|x| (x.t, x.orthogonality_error))
                .collect(),
        ),
    ];
    panel(
        &root,
        &panels[2],
        "matrix lerp is not a rotation: determinant and orthogonality error",
        (0.0, 1.5),
        &[0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5],
        &det_curves,
    )?;
    panel(
        &root,
        &panels[3],
        "gimbal lock: ZYX angles (deg) along a slerp 6 deg from pitch 90",
        (-200.0, 240.0),
        &[-180.0, -90.0, 0.0, 90.0, 180.0],
        &gimbal_curves(zyx)?,
    )?;
    root.present()?;
    println!("wrote {path}");
    Ok(())
}
