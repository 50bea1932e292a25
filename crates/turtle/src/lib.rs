//! Turtle interpretation of module strings (cpfg manual §6, thesis §2.2): the turtle's frame
//! (heading H, left L, up U), its moves and rotations, scale, branches, and tropisms, with
//! cpfg's formulas (cpfg-turtle notes) so that query modules `?P ?H ?L ?U ?Q` get the values
//! cpfg writes. The turtle receives commands through the dispatcher interface
//! [`sprig_lsystem::Interpreter`]; geometry (generalized cylinders, surfaces) builds on it.

pub mod builder;
pub mod hair;
pub mod hair_path;
pub mod settings;
pub mod texture_space;

pub use builder::{GeometrySettings, SceneBuilder, SurfaceDef, TextureV};
pub use settings::{Movement, OldTropism, Settings};

use glam::DVec3;
use settings::MAX_MOVEMENTS;
use sprig_lsystem::{Interpreter, Module};
use sprig_scene::vector::{Quat, turn};

/// Everything `[` saves and `]` restores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    pub position: DVec3,
    pub heading: DVec3,
    pub left: DVec3,
    pub up: DVec3,
    /// The frame at the end of the last `F` or `G` (tropisms keep twist relative to it).
    pub prev_heading: DVec3,
    pub prev_up: DVec3,
    pub scale: f32,
    pub width: f32,
    /// The old tropism's elasticity (`_`).
    pub old_elasticity: f32,
    /// The elasticity of each `tropism:`/`torque:` line.
    pub elasticity: [f64; MAX_MOVEMENTS],
    /// Drawing parameters (colours, sides, contour, texture, cylinder tangents).
    pub drawing: Drawing,
    /// What the hair modules set (thesis Table 7.1).
    pub hair: hair::HairState,
}

/// The turtle's drawing parameters (cpfg manual §6.3, §6.7), saved by `[` with the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drawing {
    /// Colour or material index, absolute (256 + the index the model writes).
    pub color: u16,
    pub back_color: u16,
    /// Sides of cylinders (`@!`, `contour sides:`).
    pub sides: u32,
    /// Contour of generalized cylinders (`@#`; 0 is the circle).
    pub contour: i32,
    /// Texture of the view file (`@Tx`; 0: none).
    pub texture: u16,
    /// `@Gt(in, out)`: tangent factors of the cylinder axis.
    pub tangents: (f32, f32),
    /// `@Gr`: radius tangents arriving and leaving, as (dt, dradius).
    pub radius_tangents: ([f64; 2], [f64; 2]),
    /// `@Gr(1)`: radius tangents are scaled by the segment length.
    pub scale_radius_tangents: bool,
    /// Texture coordinate v along lines and cylinders (cpfg's `tex_t`).
    pub tex_v: f64,
    /// The material of the last material module (`@Mt`): a root node of the scene's
    /// material library. Saved by `[` like the colour.
    pub material: Option<u32>,
}

/// The turtle.
#[derive(Debug, Clone)]
pub struct Turtle {
    pub settings: Settings,
    pub state: State,
    stack: Vec<State>,
    /// Scales of `?(id, s)` … `$` (a stack of its own, not saved by `[`).
    sub_scales: Vec<f64>,
    sin_angle: f64,
    cos_angle: f64,
}

fn deg(a: f64) -> f64 {
    (a * std::f64::consts::PI) / 180.0
}

impl Turtle {
    pub fn new(settings: Settings) -> Turtle {
        let a = deg(settings.angle as f64);
        let mut t = Turtle {
            state: Self::initial(&settings),
            sin_angle: a.sin(),
            cos_angle: a.cos(),
            stack: Vec::new(),
            sub_scales: Vec::new(),
            settings,
        };
        t.reset();
        t
    }

    fn initial(s: &Settings) -> State {
        let mut elasticity = [0.0; MAX_MOVEMENTS];
        for (e, m) in elasticity.iter_mut().zip(&s.movements) {
            *e = m.elasticity;
        }
        State {
            position: DVec3::ZERO,
            heading: DVec3::Y,
            left: DVec3::new(-1.0, 0.0, 0.0),
            up: DVec3::new(0.0, 0.0, -1.0),
            prev_heading: DVec3::Y,
            prev_up: DVec3::new(0.0, 0.0, -1.0),
            scale: s.initial_scale,
            width: s.initial_width,
            old_elasticity: s.old_tropism.elasticity,
            elasticity,
            drawing: Drawing {
                color: 256 + s.initial_color,
                back_color: 256 + s.initial_back_color.unwrap_or(s.initial_color),
                sides: s.contour_sides.max(3),
                contour: 0,
                texture: 0,
                tangents: (1.2, 1.2),
                radius_tangents: ([0.0; 2], [0.0; 2]),
                scale_radius_tangents: false,
                tex_v: 0.0,
                material: None,
            },
            hair: hair::HairState::default(),
        }
    }

    /// `;`, `,`, `@;`, `@,`: cpfg's colour arithmetic — `;` wraps once on the high side of
    /// set 1, `,` once on the low side (cpfg-files notes §3.4).
    fn color(&mut self, up: bool, back: bool, m: Option<&Module>) {
        let inc = if back {
            self.settings.back_color_increment
        } else {
            self.settings.color_increment
        } as i32;
        let d = &mut self.state.drawing;
        let cur = if back { d.back_color } else { d.color } as i32;
        let mut v = match m.filter(|m| m.param_count() > 0) {
            Some(m) => (m.param(0) as i32).saturating_add(256),
            None if up => cur + inc,
            None => cur - inc,
        };
        if up && v > 511 {
            v -= 256;
        } else if !up && v < 256 {
            v += 256;
        }
        let v = v.clamp(0, u16::MAX as i32) as u16;
        if back {
            d.back_color = v;
        } else {
            d.color = v;
            if self.settings.initial_back_color.is_none() {
                d.back_color = v;
            }
        }
    }

    /// `#` and `!`: the width (a diameter) set to the parameter times the scale, or changed by
    /// the increment.
    fn width(&mut self, wider: bool, m: &Module) {
        let s = &mut self.state;
        let w = if m.param_count() > 0 {
            m.param(0) * s.scale
        } else if wider {
            s.width + self.settings.width_increment * s.scale
        } else {
            s.width - self.settings.width_increment * s.scale
        };
        s.width = w.max(1e-7);
    }

    /// Back to the initial state (the start of an interpretation pass).
    pub fn reset(&mut self) {
        self.state = Self::initial(&self.settings);
        self.stack.clear();
        self.sub_scales.clear();
        self.sub_scales.push(self.settings.initial_scale as f64);
    }

    /// The (s, c) of a rotation: the default angle or the module's first parameter.
    fn angle(&self, m: &Module) -> (f64, f64) {
        if m.param_count() > 0 {
            let a = deg(m.param(0) as f64);
            (a.sin(), a.cos())
        } else {
            (self.sin_angle, self.cos_angle)
        }
    }

    fn rotate(&mut self, m: &Module) {
        let (s, c) = self.angle(m);
        let st = &mut self.state;
        match m.symbol {
            b'+' => turn(&mut st.heading, &mut st.left, s, c),
            b'-' => turn(&mut st.heading, &mut st.left, -s, c),
            b'&' => turn(&mut st.heading, &mut st.up, s, c),
            b'^' => turn(&mut st.heading, &mut st.up, -s, c),
            b'/' => turn(&mut st.left, &mut st.up, s, c),
            b'\\' => turn(&mut st.left, &mut st.up, -s, c),
            _ => turn(&mut st.heading, &mut st.left, 0.0, -1.0),
        }
    }

    /// `F f G g`: tropisms before the move, the move, the old bend after it.
    fn forward(&mut self, m: &Module) {
        self.new_tropisms();
        let step = if m.param_count() > 0 { m.param(0) } else { 1.0 };
        let len = (step * self.state.scale) as f64;
        self.state.position += self.state.heading * len;
        if self.state.old_elasticity != 0.0 {
            self.bend();
        }
        if matches!(m.symbol, b'F' | b'G') {
            self.state.prev_heading = self.state.heading;
            self.state.prev_up = self.state.up;
        }
    }

    /// The old tropism: H turns towards U, then towards L, by the elasticity times the
    /// tropism direction's component.
    fn bend(&mut self) {
        let st = &mut self.state;
        let t = DVec3::from(self.settings.old_tropism.direction);
        let e = st.old_elasticity as f64;
        let b = e * t.dot(st.up);
        turn(&mut st.heading, &mut st.up, b, (1.0 - b * b).sqrt());
        let b = e * t.dot(st.left);
        turn(&mut st.heading, &mut st.left, b, (1.0 - b * b).sqrt());
    }

    /// The new tropisms (`tropism:` lines) and torques, before every move.
    fn new_tropisms(&mut self) {
        if self.settings.movements.is_empty() {
            return;
        }
        let st = &mut self.state;
        let mut v = DVec3::ZERO;
        for (m, &e) in self.settings.movements.iter().zip(&st.elasticity) {
            if !m.torque {
                v += DVec3::from(m.direction) * (e * m.cos_angle);
            }
        }
        for (m, &e) in self.settings.movements.iter().zip(&st.elasticity) {
            if m.torque || m.sin_angle == 0.0 {
                continue;
            }
            let direction = DVec3::from(m.direction);
            let mut w = st.heading.cross(direction);
            let mut n = w.length();
            if n < 1e-7 {
                w = st.left;
                n = 1.0;
            }
            v += direction.cross(w) * (e * m.sin_angle / n);
        }
        let r = st.heading.cross(v);
        let m = r.length();
        if m >= 1e-6 {
            let m1 = m.min(1.0);
            let axis = r * (1.0 / m1);
            let q = Quat::new((-m1 / 2.0).cos(), axis * (-m1 / 2.0).sin());
            st.heading = q.rotate(st.heading);
            self.twist_free();
        }
        self.torque();
    }

    fn torque(&mut self) {
        let st = &mut self.state;
        let mut d = DVec3::ZERO;
        let mut any = false;
        for (m, &e) in self.settings.movements.iter().zip(&st.elasticity) {
            if m.torque {
                d += DVec3::from(m.direction) * e;
                any = true;
            }
        }
        let len = d.length();
        if !any || len == 0.0 {
            return;
        }
        let x = st.heading.cross(d.normalize());
        if x.dot(x) > 1e-8 {
            let y = st.up.cross(x.cross(st.heading) * len);
            let n = y.length();
            if n >= 1e-7 {
                let n1 = n.min(1.0);
                let axis = y * (1.0 / n1);
                let q = Quat::new((n1 / 2.0).cos(), axis * (n1 / 2.0).sin());
                st.up = q.rotate(st.up);
                st.left = st.heading.cross(st.up);
            }
            st.prev_heading = st.heading;
            st.prev_up = st.up;
        }
    }

    /// Turns the previous up vector by the smallest rotation that takes the previous
    /// heading to the current one; left follows.
    fn twist_free(&mut self) {
        let st = &mut self.state;
        let r = st.heading.cross(st.prev_heading);
        let n = r.length();
        if n > 1e-6 {
            st.up = st.prev_up;
            let n1 = n.min(1.0);
            let mut half = n1.asin() / 2.0;
            if st.heading.dot(st.prev_heading) < 0.0 {
                half = std::f64::consts::FRAC_PI_2 - half;
            }
            let axis = r * (1.0 / n1);
            let q = Quat::new(half.cos(), axis * half.sin());
            st.up = q.rotate(st.up);
        }
        st.left = st.heading.cross(st.up);
    }

    /// `@` commands: `@M`, `@R`, `@v`, `@D`, `@Di`, `@Dd`, `@Ts`, `@Ti`, `@Td`, `@Tp`, `@Tf`.
    fn at_command(&mut self, modules: &[Module]) {
        let Some(f) = modules.get(1) else {
            return;
        };
        let sub = modules.get(2);
        let p = |m: &Module, i: usize| m.param(i) as f64;
        match (f.symbol, sub.map(|s| s.symbol)) {
            (b'M', _) if f.param_count() >= 2 => {
                self.state.position = DVec3::new(
                    p(f, 0),
                    p(f, 1),
                    if f.param_count() >= 3 { p(f, 2) } else { 0.0 },
                );
            }
            (b'R', _) if f.param_count() >= 2 => self.set_heading(f),
            (b'v', _) => {
                let st = &mut self.state;
                let h = st.heading;
                if h.y > -1.0 && h.y < 1.0 {
                    st.left = DVec3::new(h.z, 0.0, -h.x).normalize();
                    st.up = st.left.cross(h);
                }
            }
            (b'D', _) if f.param_count() > 0 => self.state.scale = f.param(0),
            (b'D', Some(c @ (b'i' | b'd'))) => {
                let sub = sub.copied().unwrap_or(*f);
                let m = if sub.param_count() > 0 {
                    sub.param(0)
                } else {
                    self.settings.scale_multiplier
                };
                if m != 0.0 {
                    self.state.scale = if c == b'i' {
                        self.state.scale * m
                    } else {
                        self.state.scale / m
                    };
                }
            }
            (b'T', Some(c @ (b's' | b'i' | b'd'))) => {
                let Some(sub) = sub.filter(|s| s.param_count() > 0) else {
                    return;
                };
                let id = sub.param(0) as i16 as i32 - 1;
                let Some(k) = usize::try_from(id)
                    .ok()
                    .filter(|&k| k < self.settings.movements.len())
                else {
                    return;
                };
                let value = (sub.param_count() > 1).then(|| sub.param(1) as f64);
                let step = self.settings.movements[k].step;
                let e = &mut self.state.elasticity[k];
                match c {
                    b's' => *e = value.unwrap_or(0.0),
                    b'i' => *e += value.unwrap_or(step),
                    _ => *e -= value.unwrap_or(step),
                }
            }
            (b';', _) => self.color(true, true, Some(f)),
            (b',', _) => self.color(false, true, Some(f)),
            (b'!', _) => {
                self.state.drawing.sides = if f.param_count() > 0 {
                    (f.param(0) as i64).max(3) as u32
                } else {
                    8
                }
            }
            (b'#', _) => {
                self.state.drawing.contour = if f.param_count() > 0 {
                    f.param(0) as i32
                } else {
                    0
                }
            }
            (b'T', Some(b'x')) => {
                let sub = sub.copied().unwrap_or(*f);
                self.state.drawing.texture = if sub.param_count() > 0 {
                    sub.param(0).max(0.0) as u16
                } else {
                    0
                };
            }
            (b'G', Some(b't')) => {
                if let Some(s) = sub.filter(|s| s.param_count() > 0) {
                    let a = s.param(0);
                    self.state.drawing.tangents =
                        (a, if s.param_count() > 1 { s.param(1) } else { a });
                }
            }
            (b'G', Some(b'r')) => {
                if let Some(s) = sub.filter(|s| s.param_count() > 0) {
                    let v = |i: usize| s.param(i) as f64;
                    let tangent = |a: f64, l: f64| [l * deg(a).cos(), l * deg(a).sin()];
                    let d = &mut self.state.drawing;
                    match s.param_count() {
                        1 => d.scale_radius_tangents = v(0) != 0.0,
                        2 | 3 => {
                            let t = tangent(v(0), v(1));
                            d.radius_tangents = (t, t);
                        }
                        _ => d.radius_tangents = (tangent(v(0), v(1)), tangent(v(2), v(3))),
                    }
                }
            }
            (b'T', Some(b'p')) => self.twist_free(),
            (b'T', Some(b'f')) => {
                self.state.prev_heading = self.state.heading;
                self.state.prev_up = self.state.up;
            }
            _ => {}
        }
    }

    fn set_heading(&mut self, f: &Module) {
        let n = f.param_count();
        let p = |i: usize| f.param(i) as f64;
        let h = DVec3::new(p(0), p(1), if n >= 3 { p(2) } else { 0.0 });
        let st = &mut self.state;
        st.heading = if h.dot(h) == 0.0 {
            DVec3::Y
        } else {
            h.normalize()
        };
        if n >= 6 {
            let u = DVec3::new(p(3), p(4), p(5));
            if u.dot(u) != 0.0 && u.dot(st.heading) == 0.0 {
                st.up = u.normalize();
                st.left = st.heading.cross(st.up);
                return;
            }
        }
        self.twist_free();
    }

    /// `?(id, s)`: the scale becomes the sub-L-system stack's top times s; `$` restores.
    fn enter_subsystem(&mut self, m: &Module) {
        let s = if m.param_count() > 1 {
            m.param(1) as f64
        } else {
            1.0
        };
        let top = *self.sub_scales.last().unwrap_or(&1.0);
        let new = top * s;
        self.sub_scales.push(new);
        self.state.scale = new as f32;
        if top != 0.0 {
            self.state.width = (self.state.width as f64 * new / top) as f32;
        }
    }

    fn leave_subsystem(&mut self) {
        if self.sub_scales.len() > 1 {
            let old = self.sub_scales.pop().unwrap_or(1.0);
            let top = *self.sub_scales.last().unwrap_or(&1.0);
            self.state.scale = top as f32;
            if old != 0.0 {
                self.state.width = (self.state.width as f64 * top / old) as f32;
            }
        }
    }

    /// After `~x(s)`: the jump to the surface's end point, `P += s·scale·(E.x L + E.y H +
    /// E.z U)` in single precision as cpfg computes it (only the first parameter counts).
    fn surface_jump(&mut self, id: &Module) {
        let Some(&(_, e)) = self
            .settings
            .surface_ends
            .iter()
            .find(|(s, _)| *s == id.symbol)
        else {
            return;
        };
        let s = if id.param_count() > 0 {
            id.param(0)
        } else {
            1.0
        } * self.state.scale;
        let st = &mut self.state;
        for k in 0..3 {
            let d = e[0] as f32 * s * st.left[k] as f32
                + e[1] as f32 * s * st.heading[k] as f32
                + e[2] as f32 * s * st.up[k] as f32;
            st.position[k] = (d + st.position[k] as f32) as f64;
        }
    }

    /// The orientation as a quaternion (x, y, z, w), for `?Q`.
    fn quaternion(&self) -> [f64; 4] {
        let (h, l, u) = (self.state.heading, self.state.left, self.state.up);
        let w2 = (1.0 + h[0] + l[1] + u[2]) / 4.0;
        if w2 > 1e-10 {
            let w = w2.sqrt();
            return [
                (l[2] - u[1]) / (4.0 * w),
                (u[0] - h[2]) / (4.0 * w),
                (h[1] - l[0]) / (4.0 * w),
                w,
            ];
        }
        let x2 = -(l[1] + u[2]) / 2.0;
        if x2 > 1e-10 {
            let x = x2.sqrt();
            return [x, h[1] / (2.0 * x), h[2] / (2.0 * x), 0.0];
        }
        let y2 = (1.0 - u[2]) / 2.0;
        if y2 > 1e-10 {
            let y = y2.sqrt();
            return [0.0, y, l[2] / (2.0 * y), 0.0];
        }
        [0.0, 0.0, 1.0, 0.0]
    }
}

/// Whether a command has a NaN or infinite parameter (`F(sqrt(-1))`), which would put
/// NaN into every position after it: interpreters that build geometry leave it out.
pub(crate) fn has_non_finite(modules: &[Module<'_>]) -> bool {
    modules.iter().any(|m| m.params().any(|p| !p.is_finite()))
}

impl Interpreter for Turtle {
    fn begin(&mut self) {
        self.reset();
    }

    fn command(&mut self, modules: &[Module<'_>], _origin: u32) {
        let Some(m) = modules.first() else {
            return;
        };
        match m.symbol {
            b'+' | b'-' | b'&' | b'^' | b'/' | b'\\' | b'|' => self.rotate(m),
            b'F' | b'f' | b'G' | b'g' => self.forward(m),
            b'[' => self.stack.push(self.state),
            b']' => {
                if let Some(s) = self.stack.pop() {
                    self.state = s;
                }
            }
            b'@' => self.at_command(modules),
            b';' => self.color(true, false, Some(m)),
            b',' => self.color(false, false, Some(m)),
            b'#' => self.width(true, m),
            b'!' => self.width(false, m),
            b'_' => {
                self.state.old_elasticity = if m.param_count() > 0 {
                    m.param(0)
                } else {
                    self.state.old_elasticity + self.settings.old_tropism.increment
                };
            }
            b'~' => {
                if let Some(id) = modules.get(1) {
                    self.surface_jump(id);
                }
            }
            b'?' if m.param_count() > 0 => self.enter_subsystem(m),
            b'$' => self.leave_subsystem(),
            _ => {}
        }
    }

    fn query(&mut self, letter: u8) -> Option<[f64; 4]> {
        let v3 = |v: DVec3| Some(v.extend(0.0).to_array());
        match letter {
            b'P' => v3(self.state.position),
            b'H' => v3(self.state.heading),
            b'L' => v3(self.state.left),
            b'U' => v3(self.state.up),
            b'Q' => Some(self.quaternion()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests;
