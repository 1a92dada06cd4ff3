//! A small depth-buffered software rasterizer: shaded orthographic views of a mesh for the
//! preview images.

use crate::mesh::TriMesh;
use crate::vec3::{self, Vec3};

/// An orthographic camera: screen right, screen up, and the direction towards the viewer.
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub right: Vec3,
    pub up: Vec3,
    pub toward_viewer: Vec3,
    /// Darken with depth (shows the inside of open containers seen from above).
    pub depth_cue: bool,
}

/// Looking along −z: x to the right, y up.
pub const SIDE: View = View { right: [1.0, 0.0, 0.0], up: [0.0, 1.0, 0.0], toward_viewer: [0.0, 0.0, 1.0], depth_cue: false };
/// Looking down along −y: x to the right, −z up.
pub const TOP: View = View { right: [1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0], toward_viewer: [0.0, 1.0, 0.0], depth_cue: true };

/// A rendered view: per pixel, the brightness in [0, 1] of the nearest surface, if any.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub shade: Vec<Option<f32>>,
}

impl Image {
    pub fn at(&self, x: usize, y: usize) -> Option<f32> {
        self.shade[y * self.width + x]
    }
}

/// Renders `mesh` seen through `view` (Lambert shading, dimmed with depth if the view says so), the world point `centre` at pixel (`cx`, `cy`), with
/// `metres_per_pixel`. Both sides of every triangle are lit, so open meshes render too.
pub fn render(
    mesh: &TriMesh,
    view: &View,
    centre: Vec3,
    (cx, cy): (f64, f64),
    metres_per_pixel: f64,
    width: usize,
    height: usize,
) -> Image {
    let light = vec3::normalize(vec3::add(
        vec3::add(vec3::scale(view.right, -0.35), vec3::scale(view.up, 0.55)),
        vec3::scale(view.toward_viewer, 0.75),
    ));
    let mut depth = vec![f64::NEG_INFINITY; width * height];
    let mut shade = vec![None; width * height];
    let project = |p: Vec3| {
        let d = vec3::sub(p, centre);
        [cx + vec3::dot(d, view.right) / metres_per_pixel, cy - vec3::dot(d, view.up) / metres_per_pixel, vec3::dot(d, view.toward_viewer)]
    };
    for &t in &mesh.triangles {
        let [a, b, c] = mesh.corners(t);
        let mut n = vec3::normalize(vec3::triangle_normal(a, b, c));
        if vec3::dot(n, view.toward_viewer) < 0.0 {
            n = vec3::scale(n, -1.0);
        }
        let brightness = (0.25 + 0.75 * vec3::dot(n, light).max(0.0)) as f32;
        let [p, q, r] = [project(a), project(b), project(c)];
        let area = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        // Edge-on triangles (the walls of a box seen from above) cover no pixels; with rounding
        // they would speckle the faces they border.
        if area.abs() < 1e-6 {
            continue;
        }
        let x0 = p[0].min(q[0]).min(r[0]).floor().max(0.0) as usize;
        let x1 = (p[0].max(q[0]).max(r[0]).ceil() as usize).min(width);
        let y0 = p[1].min(q[1]).min(r[1]).floor().max(0.0) as usize;
        let y1 = (p[1].max(q[1]).max(r[1]).ceil() as usize).min(height);
        for y in y0..y1 {
            for x in x0..x1 {
                let (sx, sy) = (x as f64 + 0.5, y as f64 + 0.5);
                // Barycentric weights from edge functions, sign-normalised by the area.
                let w0 = ((q[0] - sx) * (r[1] - sy) - (q[1] - sy) * (r[0] - sx)) / area;
                let w1 = ((r[0] - sx) * (p[1] - sy) - (r[1] - sy) * (p[0] - sx)) / area;
                let w2 = 1.0 - w0 - w1;
                // A little slack closes the one-pixel cracks rounding leaves along shared edges.
                if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                    continue;
                }
                let z = w0 * p[2] + w1 * q[2] + w2 * r[2];
                let k = y * width + x;
                if z > depth[k] {
                    depth[k] = z;
                    shade[k] = Some(brightness);
                }
            }
        }
    }
    // Depth cue: farther surfaces are darker, so the inside of a hollow object stands out.
    // The range is the whole mesh's, not the visible pixels': a single flat face then keeps one
    // shade instead of amplifying rounding noise.
    let (near, far) = mesh
        .vertices
        .iter()
        .map(|&v| vec3::dot(vec3::sub(v, centre), view.toward_viewer))
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(n, f), z| (n.max(z), f.min(z)));
    if view.depth_cue && near > far {
        for (s, &z) in shade.iter_mut().zip(&depth) {
            if let Some(b) = s {
                *b *= (0.55 + 0.45 * (z - far) / (near - far)) as f32;
            }
        }
    }
    Image { width, height, shade }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::cuboid::cuboid;

    #[test]
    fn a_box_fills_its_silhouette() {
        let m = cuboid([1.0, 0.5, 1.0]);
        let img = render(&m, &SIDE, [0.0, 0.25, 0.0], (50.25, 50.25), 0.02, 100, 100);
        let filled = img.shade.iter().filter(|s| s.is_some()).count();
        // 1.0 m × 0.5 m at 2 cm per pixel is 50 × 25 pixels.
        assert_eq!(filled, 50 * 25);
    }
}
