//! The camera: a perspective or orthographic projection of `width` ×
//! `height` pixels, and the deterministic stratified samples of each pixel.

use super::vector::{add, cross, normalize, scale, sub, V3};

/// How rays leave the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// From the camera's position, `fov_deg` the vertical field of view.
    Perspective {
        /// Vertical field of view, degrees, in (0, 180).
        fov_deg: f64,
    },
    /// Parallel to the viewing direction, `ortho_height` the height of the
    /// view in world units.
    Orthographic {
        /// Height of the view.
        ortho_height: f64,
    },
}

/// A validated camera ([`Camera::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    position: V3,
    forward: V3,
    right: V3,
    up: V3,
    projection: Projection,
    /// Half the view's height: tan(fov/2) at unit distance for a
    /// perspective, ortho_height/2 for an orthographic camera (once, not
    /// per ray).
    half_height: f64,
    /// Pixels across and down.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// Samples per pixel, on a stratified grid.
    pub samples_per_pixel: usize,
}

/// Why a camera was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CameraError {
    /// `look_at` at the position, or `up` along the viewing direction.
    #[error(
        "the camera must look somewhere (look_at ≠ position) with an up that is not along the view"
    )]
    Orientation,
    /// A field of view or view height out of range.
    #[error("{0}")]
    Projection(&'static str),
}

impl Camera {
    /// A camera at `position` looking at `look_at`, `up` giving the image's
    /// vertical (made perpendicular to the view).
    pub fn new(
        position: V3,
        look_at: V3,
        up: V3,
        projection: Projection,
        (width, height): (usize, usize),
        samples_per_pixel: usize,
    ) -> Result<Self, CameraError> {
        let forward = normalize(sub(look_at, position)).ok_or(CameraError::Orientation)?;
        let right = normalize(cross(forward, up)).ok_or(CameraError::Orientation)?;
        let up = cross(right, forward);
        match projection {
            Projection::Perspective { fov_deg } if !(fov_deg > 0.0 && fov_deg < 180.0) => {
                return Err(CameraError::Projection("fov_deg must lie in (0, 180)"))
            }
            Projection::Orthographic { ortho_height }
                if !(ortho_height > 0.0 && ortho_height.is_finite()) =>
            {
                return Err(CameraError::Projection(
                    "ortho_height must be positive and finite",
                ))
            }
            _ => {}
        }
        let half_height = match projection {
            Projection::Perspective { fov_deg } => (fov_deg.to_radians() / 2.0).tan(),
            Projection::Orthographic { ortho_height } => ortho_height / 2.0,
        };
        Ok(Camera {
            position,
            forward,
            right,
            up,
            projection,
            half_height,
            width,
            height,
            samples_per_pixel,
        })
    }

    /// The offsets in [0, 1)² of the pixel's samples: the centres of an
    /// n × m grid of strata (n = ⌈√s⌉ columns, as many rows as needed, the
    /// last row's strata spread over its width), the same for every pixel.
    pub fn sample_offsets(&self) -> Vec<[f64; 2]> {
        let s = self.samples_per_pixel.max(1);
        let columns = (s as f64).sqrt().ceil() as usize;
        let rows = s.div_ceil(columns);
        (0..s)
            .map(|k| {
                let (row, col) = (k / columns, k % columns);
                let in_row = if row + 1 == rows {
                    s - row * columns
                } else {
                    columns
                };
                [
                    (col as f64 + 0.5) / in_row as f64,
                    (row as f64 + 0.5) / rows as f64,
                ]
            })
            .collect()
    }

    /// The ray (origin, unit direction) through the point `offset` of pixel
    /// (`x`, `y`), row 0 at the top.
    pub fn ray(&self, x: usize, y: usize, offset: [f64; 2]) -> (V3, V3) {
        let aspect = self.width as f64 / self.height as f64;
        // Normalised device coordinates in [−1, 1], +1 at the right and top.
        let ndc_x = 2.0 * (x as f64 + offset[0]) / self.width as f64 - 1.0;
        let ndc_y = 1.0 - 2.0 * (y as f64 + offset[1]) / self.height as f64;
        match self.projection {
            Projection::Perspective { .. } => {
                let t = self.half_height;
                let d = add(
                    self.forward,
                    add(
                        scale(self.right, ndc_x * t * aspect),
                        scale(self.up, ndc_y * t),
                    ),
                );
                (self.position, normalize(d).unwrap_or(self.forward))
            }
            Projection::Orthographic { .. } => {
                let half = self.half_height;
                let origin = add(
                    self.position,
                    add(
                        scale(self.right, ndc_x * half * aspect),
                        scale(self.up, ndc_y * half),
                    ),
                );
                (origin, self.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_ray_looks_at_the_target_and_the_corners_span_the_field_of_view() {
        let camera = Camera::new(
            [0.0, -300.0, 0.0],
            [0.0; 3],
            [0.0, 0.0, 1.0],
            Projection::Perspective { fov_deg: 90.0 },
            (2, 2),
            1,
        )
        .unwrap();
        // The top-left pixel's far corner: 45° left and up (tan 45° = 1).
        let (o, d) = camera.ray(0, 0, [0.0, 0.0]);
        assert_eq!(o, [0.0, -300.0, 0.0]);
        let s = 1.0 / 3f64.sqrt();
        for (got, want) in d.iter().zip([-s, s, s]) {
            assert!((got - want).abs() < 1e-15, "{d:?}");
        }
        // The image centre (the shared corner of the four pixels).
        assert_eq!(camera.ray(1, 1, [0.0, 0.0]).1, [0.0, 1.0, 0.0]);
        let ortho = Camera::new(
            [0.0, -300.0, 0.0],
            [0.0; 3],
            [0.0, 0.0, 1.0],
            Projection::Orthographic {
                ortho_height: 100.0,
            },
            (4, 2),
            1,
        )
        .unwrap();
        // Two pixels of 50 units down; the view is 200 wide (aspect 2).
        let (o, d) = ortho.ray(0, 0, [0.5, 0.5]);
        assert_eq!((o, d), ([-75.0, -300.0, 25.0], [0.0, 1.0, 0.0]));
    }

    #[test]
    fn samples_are_stratified_and_the_same_for_every_pixel() {
        let camera = |s| {
            Camera::new(
                [0.0; 3],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                Projection::Perspective { fov_deg: 30.0 },
                (1, 1),
                s,
            )
            .unwrap()
        };
        assert_eq!(camera(1).sample_offsets(), [[0.5, 0.5]]);
        assert_eq!(
            camera(4).sample_offsets(),
            [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]
        );
        // 3 samples: two in the first row, one centred in the second.
        assert_eq!(
            camera(3).sample_offsets(),
            [[0.25, 0.25], [0.75, 0.25], [0.5, 0.75]]
        );
        for s in 1..=64 {
            let offsets = camera(s).sample_offsets();
            assert_eq!(offsets.len(), s);
            assert!(offsets
                .iter()
                .all(|o| o.iter().all(|c| (0.0..1.0).contains(c))));
            let mean = offsets
                .iter()
                .fold([0.0, 0.0], |a, o| [a[0] + o[0], a[1] + o[1]]);
            assert!((mean[1] / s as f64 - 0.5).abs() < 0.5 / (s as f64).sqrt() + 1e-12);
        }
    }

    #[test]
    fn a_camera_must_look_somewhere() {
        let p = Projection::Perspective { fov_deg: 30.0 };
        assert_eq!(
            Camera::new([0.0; 3], [0.0; 3], [0.0, 0.0, 1.0], p, (1, 1), 1),
            Err(CameraError::Orientation)
        );
        assert_eq!(
            Camera::new([0.0; 3], [0.0, 0.0, 5.0], [0.0, 0.0, 1.0], p, (1, 1), 1),
            Err(CameraError::Orientation)
        );
        assert!(Camera::new(
            [0.0; 3],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            Projection::Perspective { fov_deg: 180.0 },
            (1, 1),
            1
        )
        .is_err());
    }
}
