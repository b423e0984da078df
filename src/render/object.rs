//! The objects a render shows — a plate, a can (cylinder with its two
//! lids) and a sphere — and where a ray meets them: the point, the outward
//! normal N and the tangent T from which the stroke azimuth is measured
//! (plate: its `tangent`; cylinder side: the axis, so that 0° is axial and
//! 90° circumferential; lids and sphere: the world direction closest to
//! the axis or +z), with B = N × T completing the frame.

use super::vector::{add, cross, dot, norm, normalize, reject, scale, sub, V3};

/// An object of the scene, validated by [`Object::plate`],
/// [`Object::cylinder`] and [`Object::sphere`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Object {
    /// A rectangle of `width` along `tangent` and `height` along
    /// normal × tangent, centred on `center`.
    Plate {
        /// Its centre.
        center: V3,
        /// Unit normal (the lit side).
        normal: V3,
        /// Unit tangent, perpendicular to the normal.
        tangent: V3,
        /// Extent along the tangent.
        width: f64,
        /// Extent across it.
        height: f64,
    },
    /// A closed cylinder: side and two flat lids.
    Cylinder {
        /// The centre of its axis.
        center: V3,
        /// Unit axis.
        axis: V3,
        /// Radius.
        radius: f64,
        /// Length along the axis.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Its centre.
        center: V3,
        /// Radius.
        radius: f64,
    },
}

/// Where a ray met an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray.
    pub distance: f64,
    /// The point.
    pub point: V3,
    /// Unit outward normal N.
    pub normal: V3,
    /// Unit tangent T ⊥ N, the stroke azimuth's 0°.
    pub tangent: V3,
}

/// Why an object was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObjectError {
    /// A size that is not positive and finite.
    #[error("{0} must be positive and finite")]
    Size(&'static str),
    /// A direction that has no length, or is not finite.
    #[error("{0} must be a non-zero, finite vector")]
    Direction(&'static str),
    /// A plate's tangent along its normal.
    #[error("the plate's tangent must not be parallel to its normal")]
    TangentAlongNormal,
    /// A point that is not finite.
    #[error("{0} must be finite")]
    Point(&'static str),
}

fn size(x: f64, name: &'static str) -> Result<f64, ObjectError> {
    (x > 0.0 && x.is_finite())
        .then_some(x)
        .ok_or(ObjectError::Size(name))
}

fn point(p: V3, name: &'static str) -> Result<V3, ObjectError> {
    p.iter()
        .all(|c| c.is_finite())
        .then_some(p)
        .ok_or(ObjectError::Point(name))
}

fn unit(d: V3, name: &'static str) -> Result<V3, ObjectError> {
    if !d.iter().all(|c| c.is_finite()) {
        return Err(ObjectError::Direction(name));
    }
    normalize(d).ok_or(ObjectError::Direction(name))
}

/// A unit vector perpendicular to the unit `n`: the world axis that is
/// least parallel to it, made perpendicular.
fn any_perpendicular(n: V3) -> V3 {
    let axis = if n[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    normalize(reject(axis, n)).unwrap_or([1.0, 0.0, 0.0])
}

/// Rays start this far (relative to the scene's scale) beyond their origin.
const EPSILON: f64 = 1e-9;

impl Object {
    /// A plate; the tangent is made exactly perpendicular to the normal.
    pub fn plate(
        center: V3,
        normal: V3,
        tangent: V3,
        width: f64,
        height: f64,
    ) -> Result<Self, ObjectError> {
        let normal = unit(normal, "object.normal")?;
        let tangent = normalize(reject(unit(tangent, "object.tangent")?, normal))
            .filter(|t| norm(*t) > 0.5)
            .ok_or(ObjectError::TangentAlongNormal)?;
        Ok(Object::Plate {
            center: point(center, "object.center")?,
            normal,
            tangent,
            width: size(width, "object.width")?,
            height: size(height, "object.height")?,
        })
    }

    /// A closed cylinder (a can: 66 mm × 115 mm is a 330 ml can).
    pub fn cylinder(center: V3, axis: V3, radius: f64, height: f64) -> Result<Self, ObjectError> {
        Ok(Object::Cylinder {
            center: point(center, "object.center")?,
            axis: unit(axis, "object.axis")?,
            radius: size(radius, "object.radius")?,
            height: size(height, "object.height")?,
        })
    }

    /// A sphere.
    pub fn sphere(center: V3, radius: f64) -> Result<Self, ObjectError> {
        Ok(Object::Sphere {
            center: point(center, "object.center")?,
            radius: size(radius, "object.radius")?,
        })
    }

    /// Surface coordinates (u, v) ∈ [0, 1]² of a point of the object, for
    /// artwork: a plate across its width (u along the tangent) and height
    /// (v along normal × tangent); a cylinder around its circumference
    /// (u = 0 on the side facing e₁, the world axis least parallel to the
    /// can's axis made perpendicular to it — +x for an upright can — and
    /// growing towards axis × e₁) and along its height (v = 1 at the lid the
    /// axis points to; the lids take the coordinates of their rim); a sphere
    /// by longitude and latitude about +z.
    pub fn surface_uv(&self, hit: &Hit) -> [f64; 2] {
        match *self {
            Object::Plate {
                center,
                normal,
                tangent,
                width,
                height,
            } => {
                let d = sub(hit.point, center);
                let b = cross(normal, tangent);
                [dot(d, tangent) / width + 0.5, dot(d, b) / height + 0.5]
            }
            Object::Cylinder {
                center,
                axis,
                height,
                ..
            } => {
                let d = sub(hit.point, center);
                let e1 = any_perpendicular(axis);
                let e2 = cross(axis, e1);
                let around = dot(d, e2).atan2(dot(d, e1)) / (2.0 * std::f64::consts::PI);
                [
                    around.rem_euclid(1.0),
                    (dot(d, axis) / height + 0.5).clamp(0.0, 1.0),
                ]
            }
            Object::Sphere { center, radius } => {
                let d = scale(sub(hit.point, center), 1.0 / radius);
                let around = d[1].atan2(d[0]) / (2.0 * std::f64::consts::PI);
                [
                    around.rem_euclid(1.0),
                    0.5 + d[2].clamp(-1.0, 1.0).asin() / std::f64::consts::PI,
                ]
            }
        }
    }

    /// The nearest hit of the ray from `origin` along the unit `direction`,
    /// if any.
    pub fn intersect(&self, origin: V3, direction: V3) -> Option<Hit> {
        match *self {
            Object::Plate {
                center,
                normal,
                tangent,
                width,
                height,
            } => {
                let b = cross(normal, tangent);
                disc_or_rectangle(origin, direction, center, normal, |d| {
                    dot(d, tangent).abs() <= width / 2.0 && dot(d, b).abs() <= height / 2.0
                })
                .map(|(distance, point)| Hit {
                    distance,
                    point,
                    normal,
                    tangent,
                })
            }
            Object::Cylinder {
                center,
                axis,
                radius,
                height,
            } => {
                let side = cylinder_side(origin, direction, center, axis, radius, height);
                let lids = [1.0, -1.0].map(|sign| {
                    let n = scale(axis, sign);
                    let c = add(center, scale(n, height / 2.0));
                    disc_or_rectangle(origin, direction, c, n, |d| dot(d, d) <= radius * radius)
                        .map(|(distance, point)| Hit {
                            distance,
                            point,
                            normal: n,
                            tangent: any_perpendicular(n),
                        })
                });
                [side, lids[0], lids[1]]
                    .into_iter()
                    .flatten()
                    .min_by(|a, b| a.distance.total_cmp(&b.distance))
            }
            Object::Sphere { center, radius } => {
                let oc = sub(origin, center);
                let b = dot(oc, direction);
                let c = dot(oc, oc) - radius * radius;
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let root = disc.sqrt();
                // The nearer root in front of the origin (stable: no
                // difference of near-equal numbers for the far root).
                let distance = [-b - root, -b + root].into_iter().find(|&s| s > EPSILON)?;
                let point = add(origin, scale(direction, distance));
                let normal = normalize(sub(point, center))?;
                Some(Hit {
                    distance,
                    point,
                    normal,
                    tangent: any_perpendicular(normal),
                })
            }
        }
    }
}

/// The ray's crossing of the plane through `center` of normal `normal`,
/// kept when `inside(point − center)`.
fn disc_or_rectangle(
    origin: V3,
    direction: V3,
    center: V3,
    normal: V3,
    inside: impl Fn(V3) -> bool,
) -> Option<(f64, V3)> {
    let denom = dot(direction, normal);
    if denom == 0.0 {
        return None;
    }
    let distance = dot(sub(center, origin), normal) / denom;
    if !(distance > EPSILON && distance.is_finite()) {
        return None;
    }
    let point = add(origin, scale(direction, distance));
    inside(sub(point, center)).then_some((distance, point))
}

/// The ray's nearest crossing of a cylinder's side, within its height.
fn cylinder_side(
    origin: V3,
    direction: V3,
    center: V3,
    axis: V3,
    radius: f64,
    height: f64,
) -> Option<Hit> {
    let oc = sub(origin, center);
    let d = reject(direction, axis);
    let o = reject(oc, axis);
    let a = dot(d, d);
    if a == 0.0 {
        return None;
    }
    let b = dot(o, d);
    let c = dot(o, o) - radius * radius;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    for s in [(-b - root) / a, (-b + root) / a] {
        if s <= EPSILON {
            continue;
        }
        let point = add(origin, scale(direction, s));
        let along = dot(sub(point, center), axis);
        if along.abs() > height / 2.0 {
            continue;
        }
        let normal = normalize(reject(sub(point, center), axis))?;
        // The far root sees the inside of the side: the can is closed, so a
        // ray that reaches it has already met a lid.
        return Some(Hit {
            distance: s,
            point,
            normal,
            tangent: axis,
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_down_the_middle_meets_each_object_where_geometry_says() {
        let down = [0.0, 0.0, -1.0];
        let plate = Object::plate([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.3], 4.0, 2.0).unwrap();
        let hit = plate.intersect([1.0, 0.5, 10.0], down).unwrap();
        assert_eq!((hit.distance, hit.point), (10.0, [1.0, 0.5, 0.0]));
        assert_eq!(
            (hit.normal, hit.tangent),
            ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
        );
        assert_eq!(plate.surface_uv(&hit), [0.75, 0.75]);
        // Outside its width (2 from the centre) and height (1): no hit.
        assert!(plate.intersect([2.1, 0.0, 10.0], down).is_none());
        assert!(plate.intersect([0.0, 1.1, 10.0], down).is_none());

        let sphere = Object::sphere([0.0, 0.0, 0.0], 2.0).unwrap();
        let hit = sphere.intersect([0.0, 0.0, 10.0], down).unwrap();
        assert_eq!((hit.distance, hit.normal), (8.0, [0.0, 0.0, 1.0]));
        // Grazing the sphere at x = 2 − δ.
        assert!(sphere.intersect([2.0 + 1e-9, 0.0, 10.0], down).is_none());

        // A can along z, seen from the side (−y): the side at y = −r, normal
        // −y, tangent the axis; from above, the lid.
        let can = Object::cylinder([0.0; 3], [0.0, 0.0, 1.0], 33.0, 115.0).unwrap();
        let hit = can.intersect([0.0, -300.0, 10.0], [0.0, 1.0, 0.0]).unwrap();
        assert_eq!((hit.distance, hit.point), (267.0, [0.0, -33.0, 10.0]));
        assert_eq!(
            (hit.normal, hit.tangent),
            ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0])
        );
        let hit = can.intersect([5.0, 5.0, 300.0], down).unwrap();
        assert_eq!((hit.distance, hit.normal), (300.0 - 57.5, [0.0, 0.0, 1.0]));
        // Above the can's top, beside it: nothing.
        assert!(can
            .intersect([0.0, -300.0, 58.0], [0.0, 1.0, 0.0])
            .is_none());
        assert!(can.intersect([34.0, 0.0, 300.0], down).is_none());
        // The side's surface coordinates run round the can and up it.
        let [u, v] = can.surface_uv(
            &can.intersect([0.0, -300.0, 57.5 / 2.0], [0.0, 1.0, 0.0])
                .unwrap(),
        );
        assert!((v - 0.75).abs() < 1e-15 && (0.0..1.0).contains(&u));
    }

    #[test]
    fn objects_refuse_degenerate_sizes_and_directions() {
        assert_eq!(
            Object::plate([0.0; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0], 1.0, 1.0),
            Err(ObjectError::TangentAlongNormal)
        );
        assert_eq!(
            Object::cylinder([0.0; 3], [0.0; 3], 1.0, 1.0),
            Err(ObjectError::Direction("object.axis"))
        );
        assert_eq!(
            Object::sphere([0.0; 3], 0.0),
            Err(ObjectError::Size("object.radius"))
        );
        assert_eq!(
            Object::sphere([f64::NAN, 0.0, 0.0], 1.0),
            Err(ObjectError::Point("object.center"))
        );
        assert_eq!(
            Object::cylinder([0.0; 3], [0.0, 0.0, 1.0], 1.0, f64::INFINITY),
            Err(ObjectError::Size("object.height"))
        );
    }
}
