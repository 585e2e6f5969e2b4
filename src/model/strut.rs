//! Suspension struts: the whole suspension between sprung and unsprung mass as a two-terminal
//! network of springs (F = k x), dampers (F = c v), inerters (F = b dv/dt, Smith 2002) and the
//! paper's variable inerter, combined in parallel (forces add) and in series (the same force,
//! deflections add), nested freely.
//!
//! Its serde form is the spec's and names its inputs in cache keys: each node is a one-key map
//! (`{"spring": 22000}`, `{"parallel": {"0": ..., "1": ...}}`), list positions becoming map keys so
//! every element value has a dotted path (`parallel.1.series.1.inerter`). An element's optional
//! `name` is a second spelling of that path (`{ inerter: 300, name: b1 }` makes `b1` mean it);
//! names are labels, not inputs, and never enter a key.

use super::flywheel::FlywheelDesign;
use super::variable_inerter::{VariableInerter, VariableModel, SLIDER_DAMPING};
use serde::ser::{Serialize, SerializeMap, Serializer};

/// One node of a strut network, with its optional name.
#[derive(Debug, Clone, PartialEq)]
pub struct Strut {
    pub element: Element,
    pub name: Option<String>,
}

/// What a node is.
#[derive(Debug, Clone, PartialEq)]
pub enum Element {
    /// k [N/m]
    Spring(f64),
    /// c [N s/m]
    Damper(f64),
    /// Constant inertance b [kg].
    Inerter(f64),
    /// The paper's flywheel on its ball-screw: b(omega) (Eqs 2-8), in one of the models of
    /// model::variable_inerter (quasi-static sliders by default).
    VariableInerter(VariableInerter),
    Parallel(Vec<Strut>),
    Series(Vec<Strut>),
}

/// The spec's words for the elements and combinators, in the order the reference lists them.
pub const SPRING: &str = "spring";
pub const DAMPER: &str = "damper";
pub const INERTER: &str = "inerter";
pub const VARIABLE_INERTER: &str = "variable_inerter";
pub const PARALLEL: &str = "parallel";
pub const SERIES: &str = "series";
pub const KEYWORDS: [&str; 6] = [SPRING, DAMPER, INERTER, VARIABLE_INERTER, PARALLEL, SERIES];

const FLYWHEEL: &str = "flywheel";

impl Element {
    pub fn keyword(&self) -> &'static str {
        match self {
            Element::Spring(_) => SPRING,
            Element::Damper(_) => DAMPER,
            Element::Inerter(_) => INERTER,
            Element::VariableInerter(_) => VARIABLE_INERTER,
            Element::Parallel(_) => PARALLEL,
            Element::Series(_) => SERIES,
        }
    }
}

impl Serialize for Strut {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        struct Children<'a>(&'a [Strut]);
        impl Serialize for Children<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut m = s.serialize_map(Some(self.0.len()))?;
                for (i, child) in self.0.iter().enumerate() {
                    m.serialize_entry(&i.to_string(), child)?;
                }
                m.end()
            }
        }
        let mut m = s.serialize_map(Some(1))?;
        let key = self.element.keyword();
        match &self.element {
            Element::Spring(x) | Element::Damper(x) | Element::Inerter(x) => m.serialize_entry(key, x)?,
            Element::VariableInerter(v) => m.serialize_entry(key, v)?,
            Element::Parallel(c) | Element::Series(c) => m.serialize_entry(key, &Children(c))?,
        }
        m.end()
    }
}

/// A strut that cannot be used, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StrutError {
    #[error("the strut decouples the masses: no path of non-zero elements joins them")]
    Decoupled,
    #[error(
        "the strut has no static stiffness path (every path between the masses passes a damper or an inerter), \
         so the body has no rest height; put a spring in parallel"
    )]
    NoStaticStiffness,
    #[error("{0}")]
    Invalid(String),
}

impl Strut {
    pub fn new(element: Element) -> Strut {
        Strut { element, name: None }
    }

    /// The paper's layout (Eqs 9-10): spring, damper and a constant inerter side by side.
    pub fn parallel_layout(stiffness: f64, damping: f64, inertance: f64) -> Strut {
        Strut::new(Element::Parallel(vec![
            Strut::new(Element::Spring(stiffness)),
            Strut::new(Element::Damper(damping)),
            Strut::new(Element::Inerter(inertance)),
        ]))
    }

    /// Whether the node passes any force: a non-zero element, a parallel with such a branch, a
    /// series of such nodes. (A zero spring, damper or inerter is an open circuit.)
    pub fn transmits(&self) -> bool {
        match &self.element {
            Element::Spring(x) | Element::Damper(x) | Element::Inerter(x) => *x != 0.0,
            Element::VariableInerter(_) => true,
            Element::Parallel(c) => c.iter().any(Strut::transmits),
            Element::Series(c) => !c.is_empty() && c.iter().all(Strut::transmits),
        }
    }

    /// The stiffness left as the frequency goes to zero [N/m] (lim s Y(s)): springs add in
    /// parallel, combine as 1/sum(1/k) in series, and a damper or inerter contributes none.
    pub fn static_stiffness(&self) -> f64 {
        match &self.element {
            Element::Spring(k) => *k,
            Element::Damper(_) | Element::Inerter(_) | Element::VariableInerter(_) => 0.0,
            Element::Parallel(c) => c.iter().map(Strut::static_stiffness).sum(),
            Element::Series(c) => {
                let ks: Vec<f64> = c.iter().map(Strut::static_stiffness).collect();
                if ks.is_empty() || ks.contains(&0.0) {
                    0.0
                } else {
                    1.0 / ks.iter().map(|k| 1.0 / k).sum::<f64>()
                }
            }
        }
    }

    /// Whether any node is the (non-linear) variable inerter.
    pub fn has_variable_inerter(&self) -> bool {
        match &self.element {
            Element::VariableInerter(_) => true,
            Element::Parallel(c) | Element::Series(c) => c.iter().any(Strut::has_variable_inerter),
            _ => false,
        }
    }

    /// Checks values (finite, >= 0; each combinator non-empty), the flywheels, and that the
    /// strut joins the masses with a static stiffness path. Returns the flywheels' warnings.
    pub fn check(&self) -> Result<Vec<String>, StrutError> {
        let mut warnings = Vec::new();
        self.check_values(&mut Vec::new(), &mut warnings)?;
        if !self.transmits() {
            return Err(StrutError::Decoupled);
        }
        if self.static_stiffness() <= 0.0 {
            return Err(StrutError::NoStaticStiffness);
        }
        Ok(warnings)
    }

    /// `at`: the combinators above, as (keyword, child index); the path is spelled out only
    /// for an error (an optimisation checks a strut per candidate).
    fn check_values(
        &self,
        at: &mut Vec<(&'static str, usize)>,
        warnings: &mut Vec<String>,
    ) -> Result<(), StrutError> {
        let here = |at: &[(&str, usize)], key: &str| {
            let mut path: String = at.iter().map(|(k, i)| format!("{k}.{i}.")).collect();
            path.push_str(key);
            path
        };
        match &self.element {
            Element::Spring(x) | Element::Damper(x) | Element::Inerter(x) => {
                if !(x.is_finite() && *x >= 0.0) {
                    let key = self.element.keyword();
                    return Err(StrutError::Invalid(format!(
                        "strut.{}: must be >= 0, got {x}",
                        here(at, key)
                    )));
                }
            }
            Element::VariableInerter(v) => {
                let found = v
                    .check()
                    .map_err(|e| StrutError::Invalid(format!("strut.{}: {e}", here(at, VARIABLE_INERTER))))?;
                warnings.extend(found.iter().map(|w| w.to_string()));
            }
            Element::Parallel(c) | Element::Series(c) => {
                let key = self.element.keyword();
                if c.is_empty() {
                    return Err(StrutError::Invalid(format!("strut.{}: is empty", here(at, key))));
                }
                for (i, child) in c.iter().enumerate() {
                    at.push((key, i));
                    let checked = child.check_values(at, warnings);
                    at.pop();
                    checked?;
                }
            }
        }
        Ok(())
    }

    /// Every element value's path within the strut, positional (`parallel.1.series.1.inerter`,
    /// `parallel.2.variable_inerter.flywheel.pitch`), in tree order; then each named element's
    /// alias (`b1`, `fw.pitch`).
    pub fn paths(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut named = Vec::new();
        self.walk(&mut Vec::new(), &mut |at, node| {
            let positional = position_text(self, at);
            match &node.element {
                Element::VariableInerter(v) => {
                    let p = FlywheelDesign::PARAMETERS.iter();
                    out.extend(p.clone().map(|p| format!("{positional}.{VARIABLE_INERTER}.{FLYWHEEL}.{p}")));
                    let damping = v.model == VariableModel::SliderDynamics;
                    if damping {
                        out.push(format!("{positional}.{VARIABLE_INERTER}.{SLIDER_DAMPING}"));
                    }
                    if let Some(name) = &node.name {
                        named.extend(p.map(|p| format!("{name}.{p}")));
                        if damping {
                            named.push(format!("{name}.{SLIDER_DAMPING}"));
                        }
                    }
                }
                e => {
                    out.push(if positional.is_empty() {
                        e.keyword().to_string()
                    } else {
                        format!("{positional}.{}", e.keyword())
                    });
                    named.extend(node.name.clone());
                }
            }
        });
        for p in &mut out {
            if let Some(rest) = p.strip_prefix('.') {
                *p = rest.to_string();
            }
        }
        out.extend(named);
        out
    }

    /// Calls `f` with each leaf and its position (child indices from the root).
    fn walk<'s>(&'s self, at: &mut Vec<usize>, f: &mut impl FnMut(&[usize], &'s Strut)) {
        match &self.element {
            Element::Parallel(c) | Element::Series(c) => {
                for (i, child) in c.iter().enumerate() {
                    at.push(i);
                    child.walk(at, f);
                    at.pop();
                }
            }
            _ => f(at, self),
        }
    }

    /// The position of the leaf a path (without `strut.`) points into, and the rest of the path
    /// inside it (empty for a spring, damper or inerter; the flywheel parameter of a variable
    /// inerter).
    fn locate(&self, path: &str) -> Option<(Vec<usize>, String)> {
        let (first, rest) = path.split_once('.').unwrap_or((path, ""));
        let mut hit = None;
        self.walk(&mut Vec::new(), &mut |at, node| {
            if hit.is_none() && node.name.as_deref() == Some(first) {
                hit = Some(at.to_vec());
            }
        });
        if let Some(at) = hit {
            return Some((at, rest.to_string()));
        }
        let mut node = self;
        let mut at = Vec::new();
        let mut segments = path.split('.').peekable();
        while let Some(seg) = segments.next() {
            match &node.element {
                Element::Parallel(c) | Element::Series(c) if seg == node.element.keyword() => {
                    let i: usize = segments.next()?.parse().ok()?;
                    node = c.get(i)?;
                    at.push(i);
                }
                Element::VariableInerter(_) if seg == VARIABLE_INERTER => {
                    let f = segments.next()?;
                    let p: Vec<&str> = segments.collect();
                    if f == SLIDER_DAMPING && p.is_empty() {
                        return Some((at, f.to_string()));
                    }
                    return (f == FLYWHEEL && p.len() == 1).then(|| (at, p[0].to_string()));
                }
                e if seg == e.keyword() && segments.peek().is_none() => return Some((at, String::new())),
                _ => return None,
            }
        }
        None
    }

    /// The one positional spelling of the value a path (within the strut) names: a named
    /// element's path (`b1`, `fw.pitch`) as its position (`parallel.2.inerter`,
    /// `parallel.3.variable_inerter.flywheel.pitch`). Two paths are one input exactly when
    /// their canonical paths are equal. `None` when no element has the path.
    pub fn canonical(&self, path: &str) -> Option<String> {
        self.get(path)?;
        let (at, rest) = self.locate(path)?;
        let (element, _) = self.element_at(path)?;
        let position = position_text(self, &at);
        let leaf = match element {
            Element::VariableInerter(_) if rest == SLIDER_DAMPING => format!("{VARIABLE_INERTER}.{rest}"),
            Element::VariableInerter(_) => format!("{VARIABLE_INERTER}.{FLYWHEEL}.{rest}"),
            e => e.keyword().to_string(),
        };
        Some(if position.is_empty() { leaf } else { format!("{position}.{leaf}") })
    }

    fn node_mut(&mut self, at: &[usize]) -> Option<&mut Strut> {
        let mut node = self;
        for &i in at {
            node = match &mut node.element {
                Element::Parallel(c) | Element::Series(c) => c.get_mut(i)?,
                _ => return None,
            };
        }
        Some(node)
    }

    /// The element a path (within the strut) points into, with the rest of the path inside it
    /// (empty, or a variable inerter's flywheel parameter).
    pub fn element_at(&self, path: &str) -> Option<(&Element, String)> {
        let (at, rest) = self.locate(path)?;
        let mut node = self;
        for &i in &at {
            node = match &node.element {
                Element::Parallel(c) | Element::Series(c) => c.get(i)?,
                _ => return None,
            };
        }
        Some((&node.element, rest))
    }

    /// The value at `path` (within the strut), or `None` when no element has it.
    pub fn get(&self, path: &str) -> Option<f64> {
        match self.element_at(path)? {
            (Element::Spring(x) | Element::Damper(x) | Element::Inerter(x), rest) if rest.is_empty() => {
                Some(*x)
            }
            (Element::VariableInerter(f), rest) => f.get(&rest),
            _ => None,
        }
    }

    /// Sets the value at `path`; returns whether the path exists.
    pub fn set(&mut self, path: &str, value: f64) -> Result<bool, String> {
        let Some((at, rest)) = self.locate(path) else { return Ok(false) };
        let Some(node) = self.node_mut(&at) else { return Ok(false) };
        match (&mut node.element, rest.as_str()) {
            (Element::Spring(x) | Element::Damper(x) | Element::Inerter(x), "") => {
                *x = value;
                Ok(true)
            }
            (Element::VariableInerter(v), p) if v.get(p).is_some() => v.set(p, value).map(|()| true),
            _ => Ok(false),
        }
    }
}

/// A leaf's position as path text: `parallel.1.series.0` (empty for the root).
fn position_text(root: &Strut, at: &[usize]) -> String {
    let mut node = root;
    let mut out = Vec::new();
    for &i in at {
        if let Element::Parallel(c) | Element::Series(c) = &node.element {
            out.push(format!("{}.{i}", node.element.keyword()));
            node = &c[i];
        }
    }
    out.join(".")
}

/// What sits between the masses: the paper's parallel inerter beside the vehicle's spring and
/// damper, or a whole strut (the vehicle's suspension_stiffness and suspension_damping unused).
/// Serialised as `{"inerter": ..}` or `{"strut": ..}`, so its inputs are `inerter.*` / `strut.*`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Suspension {
    Inerter(super::vehicle::Inerter),
    Strut(Strut),
}

impl Suspension {
    /// The value at an input path of the suspension (`inerter.passive.inertance`, `strut.b1`).
    pub fn get(&self, path: &str) -> Option<f64> {
        match (self, path.split_once('.')) {
            (Suspension::Strut(s), Some(("strut", rest))) => s.get(rest),
            (Suspension::Inerter(super::vehicle::Inerter::Passive { inertance }), _)
                if path == "inerter.passive.inertance" =>
            {
                Some(*inertance)
            }
            (Suspension::Inerter(super::vehicle::Inerter::Variable(v)), Some(("inerter", rest))) => {
                v.flywheel.get(rest.strip_prefix("variable.flywheel.")?)
            }
            _ => None,
        }
    }

    /// Sets the value at `path`; returns whether the suspension has it.
    pub fn set(&mut self, path: &str, value: f64) -> Result<bool, String> {
        use super::vehicle::Inerter;
        if self.get(path).is_none() {
            return Ok(false);
        }
        match self {
            Suspension::Strut(s) => s.set(&path["strut.".len()..], value),
            Suspension::Inerter(Inerter::Passive { inertance }) => {
                *inertance = value;
                Ok(true)
            }
            Suspension::Inerter(Inerter::Variable(v)) => {
                // The parameter is the path's last segment (`inputs::leaf`; the model keeps below inputs).
                let name = path.rsplit('.').next().unwrap_or(path);
                v.flywheel.set(name, value).map(|()| true).map_err(|e| e.to_string())
            }
            Suspension::Inerter(Inerter::None) => Ok(false),
        }
    }
}
