//! The variable-inertia flywheel of paper section 2 (Eqs 2-8).
//!
//! A solid annular disc (Eq 4) has `n` radial cuboid slots cut into it (Eq 5); in each slot a
//! spherical slider of diameter `t` rides on a spring (Eq 6). Spinning the flywheel pushes the
//! sliders outwards until centrifugal force balances the spring (Eq 7), up to the end of the slot
//! (Eq 8). The ball-screw turns the flywheel's moment of inertia into an inertance (Eq 2).
//!
//! The paper's stop puts a slider's centre at the slot's end, its outer half past it; a stop
//! inside the slot (`SliderStop::SlotEnd`) is the buildable variant, offered beside the paper's
//! model as an option of the design and never in its place.
//!
//! Everything here follows the equations *as printed*; where they disagree with the paper's own
//! numbers the report says so instead of this module bending to match.

use std::f64::consts::PI;
use std::fmt;

/// What Eq 7's balance and Eqs 2, 3, 6's inertance need that depends on neither the speed nor
/// the sliders' position, computed once (`FlywheelDesign::speed_independent`): the solver
/// evaluates b(omega) at every stage of every step, and recomputing (2 pi / p)^2, rho pi t^3 / 6
/// and t^2 / 10 there costs three divisions each time. The one home of Eq 7 and of b(e); each
/// factor is the design's own value, so the results are the same to the last bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedIndependent {
    /// rho pi t^3 = 6 m
    centrifugal: f64,
    /// 6 k
    six_spring: f64,
    /// r_0 = d_i/2 + a + t/2
    rest_radius: f64,
    /// (2 pi / p)^2
    gain: f64,
    /// n
    slots: f64,
    /// m = rho pi t^3 / 6
    slider_mass: f64,
    /// t^2 / 10, a slider's spin term of Eq 6
    spin: f64,
    /// J_flywheel - n J_hollow_slot
    fixed_inertia: f64,
}

impl SpeedIndependent {
    /// Eq 7: e = m w^2 r_0 / (k - m w^2), written with 6 m = rho pi t^3; infinite from the
    /// critical speed on.
    #[inline]
    pub fn free_slider_position(&self, omega: f64) -> f64 {
        let centrifugal = self.centrifugal * omega * omega;
        let denominator = self.six_spring - centrifugal;
        if denominator <= 0.0 {
            return f64::INFINITY;
        }
        centrifugal / denominator * self.rest_radius
    }

    /// b = (2 pi / p)^2 (J_fixed + n m [t^2/10 + (r_0 + e)^2]) (Eqs 2, 3, 6).
    #[inline]
    pub fn inertance_at_position(&self, slider_position: f64) -> f64 {
        let slider = self.slider_mass * (self.spin + (self.rest_radius + slider_position).powi(2));
        self.gain * (self.fixed_inertia + self.slots * slider)
    }
}

/// Where a slider's travel ends: e_max of Eq 8, the one choice every stop-dependent quantity
/// (travel, stop speed, b at the stop, the geometry check) reads through `slider_travel()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SliderStop {
    /// The paper's, e_max = L - t/2 (Eq 8, third case): the slider's centre reaches the slot's
    /// end, so its outer half lies past it; no drawn slot holds it (`SliderPastSlotEnd`).
    #[default]
    Paper,
    /// A stop inside the slot, e_max = L - t: the slider's outer edge at the slot's end, the
    /// buildable variant of the paper's geometry (not the paper's model).
    SlotEnd,
}

impl SliderStop {
    pub const ALL: [SliderStop; 2] = [SliderStop::Paper, SliderStop::SlotEnd];

    /// The spec's word for the stop.
    pub fn name(self) -> &'static str {
        match self {
            SliderStop::Paper => "paper",
            SliderStop::SlotEnd => "slot_end",
        }
    }

    pub fn from_name(name: &str) -> Option<SliderStop> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The paper's stop is left out of a design's serde form, so every cache key made before
    /// the option existed is unchanged.
    pub fn is_paper(&self) -> bool {
        *self == SliderStop::Paper
    }

    /// e_max as a formula in L and t, for messages and reports.
    pub fn formula(self) -> &'static str {
        match self {
            SliderStop::Paper => "L - t/2",
            SliderStop::SlotEnd => "L - t",
        }
    }

    /// Where the stop comes from, for messages: the paper's equation or this variant.
    pub fn source(self) -> &'static str {
        match self {
            SliderStop::Paper => "Eq 8",
            SliderStop::SlotEnd => "`slider_stop: slot_end`",
        }
    }

    /// The part of a slider's diameter t that its travel gives up: e_max = L - fraction t.
    fn diameter_fraction(self) -> f64 {
        match self {
            SliderStop::Paper => 0.5,
            SliderStop::SlotEnd => 1.0,
        }
    }
}

/// The design parameters of Table 1/Table 2, in SI units, and the slider's stop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlywheelDesign {
    /// rho [kg/m^3], shared by disc and sliders (the paper uses one material).
    pub density: f64,
    /// d_o [m].
    pub outer_diameter: f64,
    /// d_i [m], the centre hole.
    pub inner_diameter: f64,
    /// a [m], from the rim of the centre hole to the inner end of a slot.
    pub slot_offset: f64,
    /// L [m], radial length of a slot.
    pub slot_length: f64,
    /// t [m], flywheel thickness; also the slot's square cross-section and the slider diameter.
    pub thickness: f64,
    /// p [m/rev], ball-screw pitch (lead).
    pub pitch: f64,
    /// k [N/m], the spring holding each slider.
    pub spring_constant: f64,
    /// n, slots (and sliders). Zero gives a plain annular disc.
    pub slot_count: u32,
    /// Where the sliders' travel ends; the paper's unless a spec asks for `slot_end`.
    #[serde(default, skip_serializing_if = "SliderStop::is_paper")]
    pub slider_stop: SliderStop,
}

impl FlywheelDesign {
    /// Table 2: the paper's reference flywheel (aluminium).
    pub const TABLE2: FlywheelDesign = FlywheelDesign {
        density: 2700.0,
        outer_diameter: 0.15,
        inner_diameter: 0.02,
        slot_offset: 0.005,
        slot_length: 0.05,
        thickness: 0.04,
        pitch: 0.025,
        spring_constant: 1030.0,
        slot_count: 4,
        slider_stop: SliderStop::Paper,
    };

    /// Table 4: the PLA flywheel the paper puts in the quarter car. Its slots run past the rim.
    pub const TABLE4: FlywheelDesign = FlywheelDesign {
        density: 1240.0,
        outer_diameter: 0.10,
        inner_diameter: 0.02,
        slot_offset: 0.005,
        slot_length: 0.04,
        thickness: 0.03,
        pitch: 0.05,
        spring_constant: 1030.0,
        slot_count: 4,
        slider_stop: SliderStop::Paper,
    };

    /// The names of the real-valued parameters, in declaration order (`slot_count` last).
    pub const PARAMETERS: [&'static str; 9] = [
        "density",
        "outer_diameter",
        "inner_diameter",
        "slot_offset",
        "slot_length",
        "thickness",
        "pitch",
        "spring_constant",
        "slot_count",
    ];

    /// Reads a parameter by name (`slot_count` as a float).
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "density" => self.density,
            "outer_diameter" => self.outer_diameter,
            "inner_diameter" => self.inner_diameter,
            "slot_offset" => self.slot_offset,
            "slot_length" => self.slot_length,
            "thickness" => self.thickness,
            "pitch" => self.pitch,
            "spring_constant" => self.spring_constant,
            "slot_count" => self.slot_count as f64,
            _ => return None,
        })
    }

    /// Sets a parameter by name. `slot_count` must be a whole, non-negative number.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), DesignError> {
        let slot = match name {
            "density" => &mut self.density,
            "outer_diameter" => &mut self.outer_diameter,
            "inner_diameter" => &mut self.inner_diameter,
            "slot_offset" => &mut self.slot_offset,
            "slot_length" => &mut self.slot_length,
            "thickness" => &mut self.thickness,
            "pitch" => &mut self.pitch,
            "spring_constant" => &mut self.spring_constant,
            "slot_count" => {
                if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0) {
                    return Err(DesignError::Invalid {
                        field: "slot_count",
                        reason: format!("must be a whole number of slots, got {value}"),
                    });
                }
                if value > 1e6 {
                    return Err(DesignError::Invalid {
                        field: "slot_count",
                        reason: format!("must be at most 1000000 slots, got {value:e}"),
                    });
                }
                self.slot_count = value as u32;
                return Ok(());
            }
            _ => return Err(DesignError::UnknownParameter(name.to_string())),
        };
        *slot = value;
        Ok(())
    }

    /// Mass of one spherical slider of diameter t: rho pi t^3 / 6 (the factor of Eqs 6-7).
    pub fn slider_mass(&self) -> f64 {
        self.density * PI * self.thickness.powi(3) / 6.0
    }

    /// L_o = d_i/2 + a: radius of a slot's inner end (Eq 5).
    pub fn slot_inner_radius(&self) -> f64 {
        self.inner_diameter / 2.0 + self.slot_offset
    }

    /// r_0 = d_i/2 + a + t/2: radius of a slider's centre at rest (Eqs 6-7).
    pub fn slider_rest_radius(&self) -> f64 {
        self.slot_inner_radius() + self.thickness / 2.0
    }

    /// e_max: the slider's travel to its stop, L - t/2 at the paper's (Eq 8, third case), L - t
    /// at a stop inside the slot (`SliderStop`). The one home of e_max.
    pub fn slider_travel(&self) -> f64 {
        self.slot_length - self.slider_stop.diameter_fraction() * self.thickness
    }

    /// (2 pi / p)^2: turns moment of inertia into inertance (Eq 2).
    pub fn ball_screw_gain(&self) -> f64 {
        (2.0 * PI / self.pitch).powi(2)
    }

    /// J_flywheel = rho pi t (d_o^4 - d_i^4) / 32 (Eq 4).
    pub fn disc_inertia(&self) -> f64 {
        self.density * PI * self.thickness / 32.0
            * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4))
    }

    /// J_hollow_slot = rho L t^2 [ (L^2 + t^2)/12 + (L_o + L/2)^2 ] for one slot (Eq 5).
    pub fn slot_inertia(&self) -> f64 {
        let (l, t) = (self.slot_length, self.thickness);
        self.density * l * t * t * ((l * l + t * t) / 12.0 + (self.slot_inner_radius() + l / 2.0).powi(2))
    }

    /// J_slider = rho pi t^3 / 6 [ t^2/10 + (d_i/2 + a + e + t/2)^2 ] for one slider at e (Eq 6).
    pub fn slider_inertia(&self, slider_position: f64) -> f64 {
        let t = self.thickness;
        self.slider_mass() * (t * t / 10.0 + (self.slider_rest_radius() + slider_position).powi(2))
    }

    /// Eq 7 without the clamp of Eq 8: the quasi-static balance m w^2 (r_0 + e) = k e solved
    /// for e. Infinite at and past the critical speed sqrt(k/m), where no balance exists.
    pub fn free_slider_position(&self, omega: f64) -> f64 {
        self.speed_independent(0.0).free_slider_position(omega)
    }

    /// The parts of Eqs 2, 3, 6 and 7 that depend on neither the speed nor the sliders'
    /// position, with `fixed_inertia` (`fixed_inertia()`, which the caller may have at hand).
    pub fn speed_independent(&self, fixed_inertia: f64) -> SpeedIndependent {
        let t = self.thickness;
        SpeedIndependent {
            centrifugal: self.density * PI * t.powi(3),
            six_spring: 6.0 * self.spring_constant,
            rest_radius: self.slider_rest_radius(),
            gain: self.ball_screw_gain(),
            slots: self.slot_count as f64,
            slider_mass: self.slider_mass(),
            spin: t * t / 10.0,
            fixed_inertia,
        }
    }

    /// de/domega of Eq 7 without the clamp: with m = rho pi t^3 / 6, e = m w^2 r_0 / (k - m w^2),
    /// so de/dw = 2 m k r_0 w / (k - m w^2)^2. Odd in omega, zero at rest; infinite from the
    /// critical speed on, like `free_slider_position`.
    pub fn free_slider_position_rate(&self, omega: f64) -> f64 {
        let m = self.slider_mass();
        let denominator = self.spring_constant - m * omega * omega;
        if denominator <= 0.0 {
            return f64::INFINITY;
        }
        2.0 * m * self.spring_constant * self.slider_rest_radius() * omega / (denominator * denominator)
    }

    /// de/domega of Eq 8: Eq 7's rate below the stop speed, zero at and past it (the slider
    /// rests on its stop), so b(omega) has a corner there.
    pub fn slider_position_rate(&self, omega: f64) -> f64 {
        if omega.abs() >= self.stop_speed() {
            return 0.0;
        }
        self.free_slider_position_rate(omega)
    }

    /// dJ_slider/de of Eq 6 for one slider: 2 m (d_i/2 + a + e + t/2) (its spin term t^2/10
    /// does not move with e).
    pub fn slider_inertia_rate(&self, slider_position: f64) -> f64 {
        2.0 * self.slider_mass() * (self.slider_rest_radius() + slider_position)
    }

    /// db/domega of Eqs 2, 3, 6 and 8: (2 pi / p)^2 n dJ_slider/de de/domega. Zero at rest and
    /// at and past the stop speed; omega db/domega >= 0 at every speed, since e grows with |omega|.
    pub fn inertance_rate(&self, omega: f64) -> f64 {
        self.inertance_rate_with(self.slider_position(omega), self.slider_position_rate(omega))
    }

    /// db/domega = (2 pi / p)^2 n dJ_slider/de de/domega with the sliders at `slider_position`
    /// moving at `position_rate` = de/domega (the chain rule through Eqs 2, 3, 6).
    pub fn inertance_rate_with(&self, slider_position: f64, position_rate: f64) -> f64 {
        self.ball_screw_gain()
            * self.slot_count as f64
            * self.slider_inertia_rate(slider_position)
            * position_rate
    }

    /// e(omega), Eq 8: Eq 7 held to [0, e_max] (`slider_travel()`).
    ///
    /// Eq 8's first case (e = 0 while F_c < F_k) never applies as printed: the spring has no
    /// preload, so any speed above zero moves the slider a little.
    /// From `stop_speed()` on, e is exactly e_max (Eq 7 there is e_max only to rounding),
    /// so b(omega) agrees with the quarter car's "at stop" mode, which starts at the same speed.
    pub fn slider_position(&self, omega: f64) -> f64 {
        let travel = self.slider_travel().max(0.0);
        if omega.abs() >= self.stop_speed() {
            return travel;
        }
        self.free_slider_position(omega).clamp(0.0, travel)
    }

    /// The speed at which the slider reaches its stop: m w^2 (r_0 + e_max) = k e_max.
    pub fn stop_speed(&self) -> f64 {
        let travel = self.slider_travel().max(0.0);
        (self.spring_constant * travel / (self.slider_mass() * (self.slider_rest_radius() + travel))).sqrt()
    }

    /// sqrt(k/m): where Eq 7's denominator vanishes.
    pub fn critical_speed(&self) -> f64 {
        (self.spring_constant / self.slider_mass()).sqrt()
    }

    /// Every part of Eqs 2-8 at one flywheel speed.
    pub fn state_at(&self, omega: f64) -> FlywheelState {
        let e = self.slider_position(omega);
        let n = self.slot_count as f64;
        let disc = self.disc_inertia();
        let slots = n * self.slot_inertia();
        let sliders = n * self.slider_inertia(e);
        let j = disc - slots + sliders; // Eq 3
        FlywheelState {
            omega,
            slider_position: e,
            disc_inertia: disc,
            slot_inertia: slots,
            slider_inertia: sliders,
            moment_of_inertia: j,
            inertance: self.ball_screw_gain() * j, // Eq 2
        }
    }

    /// Inertance b(omega) [kg] (Eqs 2, 3, 8).
    pub fn inertance(&self, omega: f64) -> f64 {
        self.state_at(omega).inertance
    }

    /// b at rest (sliders at e = 0) and with the sliders at their stop.
    pub fn inertance_range(&self) -> (f64, f64) {
        (self.inertance(0.0), self.inertance_at_position(self.slider_travel().max(0.0)))
    }

    /// b with the sliders held at a given position.
    pub fn inertance_at_position(&self, slider_position: f64) -> f64 {
        self.inertance_with_fixed_part(self.fixed_inertia(), slider_position)
    }

    /// J_flywheel - n J_hollow_slot: the part of Eq 3 that does not move with the sliders.
    pub fn fixed_inertia(&self) -> f64 {
        self.disc_inertia() - self.slot_count as f64 * self.slot_inertia()
    }

    /// b = (2 pi / p)^2 (fixed + n J_slider(e)) (Eqs 2-3), given `fixed_inertia()` computed once,
    /// so the solver's inner loop does not re-evaluate Eqs 4-5 at every step stage.
    pub fn inertance_with_fixed_part(&self, fixed_inertia: f64, slider_position: f64) -> f64 {
        self.speed_independent(fixed_inertia).inertance_at_position(slider_position)
    }

    /// Checks a design. Errors for values no equation can use; warnings for designs that the
    /// printed equations accept but that could not be built.
    pub fn check(&self) -> Result<Vec<GeometryWarning>, DesignError> {
        let positive = [
            ("density", self.density),
            ("outer_diameter", self.outer_diameter),
            ("inner_diameter", self.inner_diameter),
            ("slot_length", self.slot_length),
            ("thickness", self.thickness),
            ("pitch", self.pitch),
            ("spring_constant", self.spring_constant),
        ];
        for (field, value) in positive.into_iter().chain([("slot_offset", self.slot_offset)]) {
            if !value.is_finite() {
                return Err(DesignError::Invalid { field, reason: format!("must be finite, got {value}") });
            }
        }
        for (field, value) in positive {
            if value <= 0.0 {
                return Err(DesignError::Invalid { field, reason: format!("must be positive, got {value}") });
            }
        }
        if self.slot_offset < 0.0 {
            return Err(DesignError::Invalid {
                field: "slot_offset",
                reason: format!("must be zero or positive, got {}", self.slot_offset),
            });
        }
        if self.inner_diameter >= self.outer_diameter {
            return Err(DesignError::Invalid {
                field: "inner_diameter",
                reason: format!(
                    "must be smaller than outer_diameter ({} m), got {} m",
                    self.outer_diameter, self.inner_diameter
                ),
            });
        }
        if self.slot_count > 0 && self.slider_travel() < 0.0 {
            return Err(DesignError::Invalid {
                field: "slot_length",
                reason: format!(
                    "a slot of {} m cannot hold a slider of diameter {} m: the travel {} of {} is {:.4} m",
                    self.slot_length,
                    self.thickness,
                    self.slider_stop.formula(),
                    self.slider_stop.source(),
                    self.slider_travel()
                ),
            });
        }
        // (2 pi / p)^2 of Eq 2 overflows for a pitch near zero: the pitch is at fault, not the
        // slots the division below would otherwise blame.
        if !self.ball_screw_gain().is_finite() {
            return Err(DesignError::Invalid {
                field: "pitch",
                reason: format!(
                    "{:e} m/rev is too fine: the ball-screw gain (2 pi / p)^2 of Eq 2 overflows",
                    self.pitch
                ),
            });
        }
        let j_min = self.inertance_range().0 / self.ball_screw_gain();
        if j_min.is_nan() || j_min <= 0.0 {
            return Err(DesignError::Invalid {
                field: "slot_length",
                reason: format!(
                    "the slots remove more inertia than the disc has: J_overall at rest is {j_min:.3e} kg m^2 (Eq 3)"
                ),
            });
        }
        let mut warnings = Vec::new();
        if self.slot_count == 0 {
            return Ok(warnings);
        }
        let rim = self.outer_diameter / 2.0;
        let slot_end = self.slot_inner_radius() + self.slot_length;
        if slot_end > rim {
            warnings.push(GeometryWarning::SlotPastRim { slot_end, rim });
        }
        let slider_edge = self.slider_rest_radius() + self.slider_travel() + self.thickness / 2.0;
        if slider_edge > slot_end.min(rim) + 1e-12 {
            warnings.push(GeometryWarning::SliderPastSlotEnd {
                slider_edge,
                slot_end: slot_end.min(rim),
                stop: self.slider_stop,
            });
        }
        if self.slot_count >= 2 {
            // Square slots of width t meet near the hub when t/2 > L_o tan(pi/n).
            let half_angle = PI / self.slot_count as f64;
            let clear = if self.slot_count == 2 {
                f64::INFINITY
            } else {
                self.slot_inner_radius() * half_angle.tan()
            };
            // Slots that just touch (Table 4: t/2 = L_o, n = 4) do not overlap; allow rounding.
            if self.thickness / 2.0 > clear * (1.0 + 1e-12) {
                warnings.push(GeometryWarning::SlotsOverlap {
                    half_width: self.thickness / 2.0,
                    clearance: clear,
                });
            }
        }
        Ok(warnings)
    }
}

/// All of Eqs 2-8 at one speed. Inertias are totals over the `n` slots and sliders.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FlywheelState {
    pub omega: f64,
    pub slider_position: f64,
    pub disc_inertia: f64,
    pub slot_inertia: f64,
    pub slider_inertia: f64,
    pub moment_of_inertia: f64,
    pub inertance: f64,
}

/// A flywheel design no equation can use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("flywheel `{field}` {reason}")]
    Invalid { field: &'static str, reason: String },
    #[error("unknown flywheel parameter `{0}`; known: {list}", list = FlywheelDesign::PARAMETERS.join(", "))]
    UnknownParameter(String),
}

/// A design the equations accept but that could not be built as drawn in Fig 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryWarning {
    /// A slot's outer end is past the rim (Eq 5 still removes its whole volume).
    SlotPastRim { slot_end: f64, rim: f64 },
    /// At its stop a slider's outer edge is past the slot's end (or the rim, where the slot
    /// runs past it); with the paper's stop always, with `slot_end` only past the rim.
    SliderPastSlotEnd { slider_edge: f64, slot_end: f64, stop: SliderStop },
    /// Neighbouring square slots meet near the hub (Eqs 3, 5 count the shared volume twice).
    SlotsOverlap { half_width: f64, clearance: f64 },
}

impl fmt::Display for GeometryWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            GeometryWarning::SlotPastRim { slot_end, rim } => write!(
                f,
                "slots run past the rim: they end at r = {:.1} mm, the rim is at {:.1} mm (Eq 5 still removes their full volume)",
                slot_end * 1e3,
                rim * 1e3
            ),
            GeometryWarning::SliderPastSlotEnd { slider_edge, slot_end, stop } => write!(
                f,
                "at its stop (e = {}, {}) a slider's outer edge is at r = {:.1} mm, past the slot's end at {:.1} mm",
                stop.formula(),
                stop.source(),
                slider_edge * 1e3,
                slot_end * 1e3
            ),
            GeometryWarning::SlotsOverlap { half_width, clearance } => write!(
                f,
                "slots overlap near the hub: half-width {:.1} mm exceeds L_o tan(pi/n) = {:.1} mm (Eqs 3, 5 count the shared volume twice)",
                half_width * 1e3,
                clearance * 1e3
            ),
        }
    }
}
