//! The scene as triangles: room surfaces and wall regions, boxes, cylinders, corner reflectors
//! and chessboards, each triangle tagged with its material and the object it belongs to.

use crate::scene::Scene;
use nalgebra::{Point3, Vector3};

/// Segments around a cylinder's circumference.
const CYLINDER_SEGMENTS: usize = 48;
/// Wall regions sit this far in front of their wall so rays meet them first, metres.
const REGION_LIFT: f64 = 0.001;

/// What the surface of an object looks like to a camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Texture {
    /// A smooth procedural variation of the albedo (+-10 %), so surfaces have edges to find.
    Grain,
    /// A chessboard: black and white squares of side `square` in the board's plane.
    Checker {
        origin: Point3<f64>,
        x: Vector3<f64>,
        y: Vector3<f64>,
        square: f64,
        squares: [u32; 2],
    },
}

/// One object of the scene (for per-object spectral samples and truth lists).
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub kind: &'static str,
    pub material: u16,
    pub texture: Texture,
}

/// A triangle of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    pub v: [Point3<f64>; 3],
    pub material: u16,
    pub object: u32,
}

impl Triangle {
    /// Unit normal by the right-hand rule of the vertex order.
    pub fn normal(&self) -> Vector3<f64> {
        (self.v[1] - self.v[0])
            .cross(&(self.v[2] - self.v[0]))
            .normalize()
    }
}

/// All triangles and objects of a scene.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    pub triangles: Vec<Triangle>,
    pub objects: Vec<Object>,
}

impl Geometry {
    fn object(&mut self, kind: &'static str, material: u16, texture: Texture) -> u32 {
        self.objects.push(Object {
            kind,
            material,
            texture,
        });
        (self.objects.len() - 1) as u32
    }

    fn quad(&mut self, c: [Point3<f64>; 4], material: u16, object: u32) {
        self.triangles.push(Triangle {
            v: [c[0], c[1], c[2]],
            material,
            object,
        });
        self.triangles.push(Triangle {
            v: [c[0], c[2], c[3]],
            material,
            object,
        });
    }

    /// Builds the triangles of a checked scene.
    pub fn of_scene(scene: &Scene) -> Geometry {
        let id = |name: &str| scene.material(name).map_or(0, |m| m.id);
        let mut g = Geometry::default();
        if let Some(room) = &scene.room {
            let [w, d, h] = room.size;
            let p = Point3::new;
            let surfaces: [(&str, [Point3<f64>; 4], &str); 6] = [
                (
                    "floor",
                    [p(0., 0., 0.), p(w, 0., 0.), p(w, d, 0.), p(0., d, 0.)],
                    &room.floor,
                ),
                (
                    "ceiling",
                    [p(0., 0., h), p(0., d, h), p(w, d, h), p(w, 0., h)],
                    &room.ceiling,
                ),
                (
                    "wall y-",
                    [p(0., 0., 0.), p(0., 0., h), p(w, 0., h), p(w, 0., 0.)],
                    &room.walls,
                ),
                (
                    "wall y+",
                    [p(0., d, 0.), p(w, d, 0.), p(w, d, h), p(0., d, h)],
                    &room.walls,
                ),
                (
                    "wall x-",
                    [p(0., 0., 0.), p(0., d, 0.), p(0., d, h), p(0., 0., h)],
                    &room.walls,
                ),
                (
                    "wall x+",
                    [p(w, 0., 0.), p(w, 0., h), p(w, d, h), p(w, d, 0.)],
                    &room.walls,
                ),
            ];
            for (kind, corners, material) in surfaces {
                let o = g.object(kind, id(material), Texture::Grain);
                g.quad(corners, id(material), o);
            }
            for r in &room.regions {
                // Origin, along-wall axis and inward normal of each wall.
                let (origin, along, inward) = match r.wall.as_str() {
                    "x-" => (p(0., 0., 0.), Vector3::y(), Vector3::x()),
                    "x+" => (p(w, 0., 0.), Vector3::y(), -Vector3::x()),
                    "y-" => (p(0., 0., 0.), Vector3::x(), Vector3::y()),
                    _ => (p(0., d, 0.), Vector3::x(), -Vector3::y()),
                };
                let at =
                    |u: f64, v: f64| origin + along * u + Vector3::z() * v + inward * REGION_LIFT;
                let mut c = [
                    at(r.u[0], r.v[0]),
                    at(r.u[1], r.v[0]),
                    at(r.u[1], r.v[1]),
                    at(r.u[0], r.v[1]),
                ];
                if along.cross(&Vector3::z()).dot(&inward) < 0.0 {
                    c.reverse();
                }
                let o = g.object("region", id(&r.material), Texture::Grain);
                g.quad(c, id(&r.material), o);
            }
        }
        for b in &scene.boxes {
            g.cuboid(Point3::from(b.min), Point3::from(b.max), id(&b.material));
        }
        for c in &scene.cylinders {
            g.cylinder(Point3::from(c.base), c.radius, c.height, id(&c.material));
        }
        for r in &scene.corner_reflectors {
            g.reflector(
                Point3::from(r.apex),
                r.edge,
                Vector3::from(r.facing),
                id(&r.material),
            );
        }
        for c in &scene.chessboards {
            let pose = c.pose.pose();
            let origin = pose * Point3::origin();
            let (x, y) = (pose.rotation * Vector3::x(), pose.rotation * Vector3::y());
            let (sx, sy) = (
                c.squares[0] as f64 * c.square,
                c.squares[1] as f64 * c.square,
            );
            let texture = Texture::Checker {
                origin,
                x,
                y,
                square: c.square,
                squares: c.squares,
            };
            let o = g.object("chessboard", 0, texture);
            g.quad(
                [
                    origin,
                    origin + x * sx,
                    origin + x * sx + y * sy,
                    origin + y * sy,
                ],
                0,
                o,
            );
        }
        g
    }

    /// An axis-aligned box with outward faces.
    fn cuboid(&mut self, lo: Point3<f64>, hi: Point3<f64>, material: u16) {
        let o = self.object("box", material, Texture::Grain);
        let c = |i: usize| {
            Point3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        for f in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            self.quad(f.map(c), material, o);
        }
    }

    /// An upright cylinder with its caps, outward faces.
    fn cylinder(&mut self, base: Point3<f64>, radius: f64, height: f64, material: u16) {
        let o = self.object("cylinder", material, Texture::Grain);
        let rim = |k: usize, z: f64| {
            let a = std::f64::consts::TAU * k as f64 / CYLINDER_SEGMENTS as f64;
            base + Vector3::new(radius * a.cos(), radius * a.sin(), z)
        };
        let top = base + Vector3::z() * height;
        for k in 0..CYLINDER_SEGMENTS {
            let (a0, a1, b0, b1) = (
                rim(k, 0.0),
                rim(k + 1, 0.0),
                rim(k, height),
                rim(k + 1, height),
            );
            self.quad([a0, a1, b1, b0], material, o);
            self.triangles.push(Triangle {
                v: [top, b0, b1],
                material,
                object: o,
            });
            self.triangles.push(Triangle {
                v: [base, a1, a0],
                material,
                object: o,
            });
        }
    }

    /// A trihedral: three right-isosceles triangles with legs `edge` along three perpendicular
    /// axes whose sum points along `facing`, faces towards the opening.
    fn reflector(&mut self, apex: Point3<f64>, edge: f64, facing: Vector3<f64>, material: u16) {
        let o = self.object("corner_reflector", material, Texture::Grain);
        let axes = reflector_axes(facing);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let mut t = Triangle {
                v: [apex, apex + axes[i] * edge, apex + axes[j] * edge],
                material,
                object: o,
            };
            if t.normal().dot(&facing) < 0.0 {
                t.v.swap(1, 2);
            }
            self.triangles.push(t);
        }
    }
}

/// Three perpendicular unit axes whose sum is along `facing` (the trihedral's symmetry axis).
pub fn reflector_axes(facing: Vector3<f64>) -> [Vector3<f64>; 3] {
    let f = facing.normalize();
    // The cube diagonal (1,1,1)/sqrt(3) rotated onto `facing`.
    let diag = Vector3::new(1.0, 1.0, 1.0).normalize();
    let r = nalgebra::Rotation3::rotation_between(&diag, &f).unwrap_or_else(|| {
        nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    [r * Vector3::x(), r * Vector3::y(), r * Vector3::z()]
}
