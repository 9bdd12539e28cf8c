//! Generators expanded: groups, repeats, grids and `use` of definitions,
//! down to a flat list of primitives ("leaves"), each with its name, its
//! inherited k and detail, and its total transform.
//!
//! Two passes. The first walks the scene tree once per distinct
//! (object, detail) pair — memoised, so `use` chains and nested repeats
//! cost nothing per copy — validating every number and reference and
//! counting with checked `u64` arithmetic how many polyhedra and vertices
//! the scene expands to (curved primitives with `detail auto` counted at
//! their minimum facets). A scene over [`MAX_POLYHEDRA`] or
//! [`MAX_VERTICES`] is refused there, before anything is allocated, naming
//! the object whose expansion crosses the limit. The second pass then
//! enumerates the leaves, which number at most [`MAX_POLYHEDRA`].
//!
//! # Names
//!
//! - An object's label is its given name, else `shape@line:column`
//!   (e.g. `box@12:1`); for a `use`, the definition's name stands for the
//!   shape (`pillar@12:1`).
//! - The children of a group are named `group/child`.
//! - The copies of a repeat are named `label[i]`, of a grid `label[i,j]`
//!   (`label[i,j,k]`), where the label is the repeat's or grid's own name
//!   when it has one, else its body's label (looking through unnamed
//!   generators). Nested generators add one bracket each, outermost first:
//!   `box@3:5[1][2]`.
//! - The body of a `use` takes the use's label.
//!
//! # Inheritance
//!
//! k and detail come from the nearest enclosing object that sets them, else
//! from `scene.defaults`, else [`crate::scene::DEFAULT_K`] and `detail
//! auto`. A `use` that sets k or detail overrides the values the
//! definition's body sets for itself.

use crate::error::{Error, ErrorKind, Num, Result};
use crate::geom::Vec3;
use crate::scene::{Detail, Location, Object, Scene, Shape, DEFAULT_K};
use std::collections::HashMap;
use std::sync::Arc;

use super::detail::{AUTO_AROUND_MIN, AUTO_BANDS_MIN};
use super::primitives::{self, Facets};
use super::transform::Affine;

/// Most polyhedra a scene may expand to.
pub const MAX_POLYHEDRA: u64 = 2_000_000;
/// Most vertices a scene may expand to (all polyhedra together).
pub const MAX_VERTICES: u64 = 20_000_000;
/// Most vertices (or hull points) one polyhedron may have.
pub const MAX_POLYHEDRON_VERTICES: u64 = 100_000;

/// One primitive of the expanded scene.
#[derive(Clone, Debug)]
pub struct Leaf<'a> {
    /// Shared with the leaf's polyhedron ([`crate::model::Polyhedron::name`]).
    pub name: Arc<str>,
    pub object: &'a Object,
    pub k: f64,
    pub detail: Detail,
    /// The primitive's frame to world ([`Leaf::transform`]).
    pub placement: Placement,
    /// Where the copy is placed: the outermost `use` it was reached
    /// through, else its own statement. Errors about placement (below the
    /// ground, overlapping) point here; errors about the shape itself at
    /// `object.at`.
    pub site: &'a Location,
}

/// A leaf's transform, kept small: a grid's million copies are most often
/// moved only, and a leaf with its whole map was 152 bytes (a million
/// boxes' list of leaves, 152 MB, touched on one thread), one moved only
/// 88.
#[derive(Clone, Debug)]
pub enum Placement {
    /// A translation: the map whose linear part is exactly the identity
    /// (every entry's bits those of 1 and +0), by this vector.
    Move(Vec3),
    /// Any other map.
    Map(Box<Affine>),
}

impl Placement {
    /// The placement of `t`: [`Placement::Move`] if `t` is exactly a
    /// translation.
    pub fn of(t: Affine) -> Placement {
        let identity = Affine::IDENTITY;
        let linear_is_identity =
            (0..3).all(|i| (0..3).all(|j| t.m[i][j].to_bits() == identity.m[i][j].to_bits()));
        if linear_is_identity {
            Placement::Move(Vec3::new(t.m[0][3], t.m[1][3], t.m[2][3]))
        } else {
            Placement::Map(Box::new(t))
        }
    }
}

impl Leaf<'_> {
    /// The primitive's frame to world: the map the expansion made, bit
    /// for bit.
    pub fn transform(&self) -> Affine {
        match &self.placement {
            Placement::Move(v) => Affine::translate(*v),
            Placement::Map(t) => **t,
        }
    }
}

/// The facets a `Detail::Fixed` stands for: bands default to half the
/// facets around, at least 2.
pub fn fixed_facets(around: u32, bands: Option<u32>) -> Facets {
    Facets {
        around,
        bands: bands.unwrap_or((around / 2).max(2)),
    }
}

/// The label of an object (see the module docs).
pub fn label(obj: &Object) -> String {
    if let Some(n) = &obj.name {
        return n.clone();
    }
    let word = match &obj.shape {
        Shape::Use { name } => name.as_str(),
        s => s.keyword(),
    };
    format!("{word}@{}:{}", obj.at.line, obj.at.column)
}

fn err(kind: ErrorKind, obj: &Object, name: &str, msg: impl Into<String>) -> Error {
    Error::new(kind, msg).object(name).at(obj.at.clone())
}

fn detail_key(d: Detail) -> (u32, u32) {
    match d {
        Detail::Auto => (0, 0),
        Detail::Fixed { around, bands } => (around, bands.map_or(0, |b| b.saturating_add(1))),
    }
}

type Counts = (u64, u64);
/// An object (by address), its resolved detail, and a `use`'s override.
type MemoKey = (usize, (u32, u32), Option<(u32, u32)>);

/// The expansion state: definitions by name and the memo of counts.
pub struct Expander<'a> {
    scene: &'a Scene,
    defs: HashMap<&'a str, usize>,
    /// Looked up once a copy (a million times for a grid of a million
    /// boxes): hashed as the renderer's pair caches are, not with SipHash.
    memo: HashMap<MemoKey, Counts, std::hash::BuildHasherDefault<crate::render::PairHasher>>,
    stack: Vec<usize>,
    default_k: f64,
    default_detail: Detail,
}

impl<'a> Expander<'a> {
    /// Indexes the definitions and checks the scene defaults.
    pub fn new(scene: &'a Scene) -> Result<Expander<'a>> {
        let mut defs = HashMap::new();
        for (i, d) in scene.definitions.iter().enumerate() {
            if let Some(&j) = defs.get(d.name.as_str()) {
                let first: &crate::scene::Definition = &scene.definitions[j];
                return Err(Error::new(
                    ErrorKind::UnknownName,
                    format!("'{}' is defined twice (first at {})", d.name, first.at),
                )
                .at(d.at.clone()));
            }
            defs.insert(d.name.as_str(), i);
        }
        let default_k = scene.defaults.k.unwrap_or(DEFAULT_K);
        if !(0.0..=1.0).contains(&default_k) {
            return Err(Error::new(
                ErrorKind::BadNumber,
                format!(
                    "default reflection coefficient k = {} is not in [0, 1]",
                    Num(default_k)
                ),
            ));
        }
        let default_detail = scene.defaults.detail.unwrap_or(Detail::Auto);
        check_detail(default_detail)
            .map_err(|m| Error::new(ErrorKind::BadNumber, format!("default {m}")))?;
        Ok(Expander {
            scene,
            defs,
            memo: HashMap::default(),
            stack: Vec::new(),
            default_k,
            default_detail,
        })
    }

    /// Validates the whole scene and counts (polyhedra, vertices), refusing
    /// scenes over the limits.
    pub fn count_scene(&mut self) -> Result<Counts> {
        let mut total: Counts = (0, 0);
        for obj in &self.scene.objects {
            let c = self.count(obj, self.default_detail, None)?;
            total = add(total, c).ok_or_else(|| too_large(obj))?;
            check_limits(obj, total)?;
        }
        Ok(total)
    }

    /// Counts one object whose enclosing detail is `inherited`; `over` is
    /// a `use`'s detail override for this object.
    fn count(
        &mut self,
        obj: &'a Object,
        inherited: Detail,
        over: Option<Detail>,
    ) -> Result<Counts> {
        let detail = over.or(obj.detail).unwrap_or(inherited);
        let key = (
            obj as *const Object as usize,
            detail_key(detail),
            over.map(detail_key),
        );
        if let Some(&c) = self.memo.get(&key) {
            return Ok(c);
        }
        let name = label(obj);
        if let Some(k) = obj.k {
            if !(0.0..=1.0).contains(&k) {
                return Err(err(
                    ErrorKind::BadNumber,
                    obj,
                    &name,
                    format!("reflection coefficient k = {} is not in [0, 1]", Num(k)),
                ));
            }
        }
        if let Some(d) = obj.detail {
            check_detail(d).map_err(|m| err(ErrorKind::BadNumber, obj, &name, m))?;
        }
        Affine::from_transforms(&obj.transforms)
            .map_err(|m| err(ErrorKind::BadNumber, obj, &name, m))?;
        let c: Counts = match &obj.shape {
            Shape::Group { children } => {
                let mut t: Counts = (0, 0);
                for ch in children {
                    let c = self.count(ch, detail, None)?;
                    t = add(t, c).ok_or_else(|| too_large(obj))?;
                    check_limits(obj, t)?;
                }
                t
            }
            Shape::Use { name: def_name } => {
                let Some(&di) = self.defs.get(def_name.as_str()) else {
                    return Err(err(
                        ErrorKind::UnknownName,
                        obj,
                        &name,
                        format!("there is no definition named '{def_name}'"),
                    ));
                };
                if self.stack.contains(&di) {
                    let chain: Vec<&str> = self
                        .stack
                        .iter()
                        .map(|&i| self.scene.definitions[i].name.as_str())
                        .collect();
                    return Err(err(
                        ErrorKind::UnknownName,
                        obj,
                        &name,
                        format!(
                            "definition '{def_name}' uses itself ({} -> {def_name})",
                            chain.join(" -> ")
                        ),
                    ));
                }
                self.stack.push(di);
                let body = &self.scene.definitions[di].body;
                let r = self.count(body, detail, over.or(obj.detail));
                self.stack.pop();
                r?
            }
            Shape::Repeat { count, step, body } => {
                if !step.is_finite() {
                    return Err(err(
                        ErrorKind::BadNumber,
                        obj,
                        &name,
                        "repeat step is not finite",
                    ));
                }
                let c = self.count(body, detail, None)?;
                mul(c, *count).ok_or_else(|| too_large(obj))?
            }
            Shape::Grid {
                counts,
                steps,
                body,
            } => {
                if counts.is_empty() || counts.len() > 3 || counts.len() != steps.len() {
                    return Err(err(
                        ErrorKind::BadNumber,
                        obj,
                        &name,
                        format!("a grid needs one to three axes, each with a count and a step (here {} counts and {} steps)", counts.len(), steps.len()),
                    ));
                }
                if steps.iter().any(|s| !s.is_finite()) {
                    return Err(err(
                        ErrorKind::BadNumber,
                        obj,
                        &name,
                        "grid step is not finite",
                    ));
                }
                let mut c = self.count(body, detail, None)?;
                for &n in counts {
                    c = mul(c, n).ok_or_else(|| too_large(obj))?;
                }
                c
            }
            Shape::Polyhedron { vertices, .. } => {
                per_polyhedron(obj, &name, vertices.len() as u64)?;
                (1, vertices.len() as u64)
            }
            Shape::Hull { points } => {
                per_polyhedron(obj, &name, points.len() as u64)?;
                (1, points.len() as u64)
            }
            shape => {
                primitives::check(shape).map_err(|m| err(ErrorKind::BadNumber, obj, &name, m))?;
                let facets = match detail {
                    Detail::Auto => Facets {
                        around: AUTO_AROUND_MIN,
                        bands: AUTO_BANDS_MIN,
                    },
                    Detail::Fixed { around, bands } => fixed_facets(around, bands),
                };
                let v = primitives::vertex_count(shape, facets).unwrap_or(0);
                per_polyhedron(obj, &name, v)?;
                (1, v)
            }
        };
        check_limits(obj, c)?;
        self.memo.insert(key, c);
        Ok(c)
    }

    /// The leaves of the scene, in file order. Call after
    /// [`Expander::count_scene`] succeeded.
    pub fn leaves(&mut self) -> Result<Vec<Leaf<'a>>> {
        // As many as counted (memoised: no second walk), so that the list
        // never regrows (a million leaves: 160 MB copied on each doubling).
        let total = self.count_scene()?.0;
        let mut out = Vec::with_capacity(usize::try_from(total).unwrap_or(0));
        let k = self.default_k;
        let d = self.default_detail;
        for obj in &self.scene.objects {
            let mut ctx = Ctx {
                prefix: String::new(),
                label: None,
                outer: Affine::IDENTITY,
                k,
                detail: d,
                over_k: None,
                over_detail: None,
                site: None,
            };
            self.expand(obj, &mut ctx, &mut out)?;
        }
        Ok(out)
    }

    /// (`ctx` by `&mut`: its label is taken, not copied; a grid's million
    /// copies each pass one.)
    fn expand(
        &mut self,
        obj: &'a Object,
        ctx: &mut Ctx<'a>,
        out: &mut Vec<Leaf<'a>>,
    ) -> Result<()> {
        let detail = ctx.over_detail.or(obj.detail).unwrap_or(ctx.detail);
        if self.count(obj, ctx.detail, ctx.over_detail)?.0 == 0 {
            return Ok(());
        }
        let k = ctx.over_k.or(obj.k).unwrap_or(ctx.k);
        let overridden = ctx.label.is_some();
        let own: Arc<str> = ctx.label.take().unwrap_or_else(|| label(obj).into());
        let own_t = Affine::from_transforms(&obj.transforms)
            .map_err(|m| err(ErrorKind::BadNumber, obj, &own, m))?;
        let world = own_t.then(&ctx.outer);
        let inner = |prefix: String, label: Option<Arc<str>>, outer: Affine| Ctx {
            prefix,
            label,
            outer,
            k,
            detail,
            over_k: None,
            over_detail: None,
            site: ctx.site,
        };
        match &obj.shape {
            Shape::Group { children } => {
                let prefix = format!("{}{own}/", ctx.prefix);
                for ch in children {
                    self.expand(ch, &mut inner(prefix.clone(), None, world), out)?;
                }
            }
            Shape::Use { name } => {
                let di = self.defs[name.as_str()];
                let body = &self.scene.definitions[di].body;
                let mut c = inner(ctx.prefix.clone(), Some(own), world);
                // The use's k and detail override the body's own.
                // An outer use's override wins over an inner one's.
                c.over_k = ctx.over_k.or(obj.k);
                c.over_detail = ctx.over_detail.or(obj.detail);
                c.site = ctx.site.or(Some(&obj.at));
                self.expand(body, &mut c, out)?;
            }
            Shape::Repeat { count, step, body } => {
                let base = repeat_label(obj, overridden.then_some(&own), body);
                for i in 0..*count {
                    let shift = Affine::translate(*step * i as f64).then(&world);
                    self.expand(
                        body,
                        &mut inner(
                            ctx.prefix.clone(),
                            Some(format!("{base}[{i}]").into()),
                            shift,
                        ),
                        out,
                    )?;
                }
            }
            Shape::Grid {
                counts,
                steps,
                body,
            } => {
                let base = repeat_label(obj, overridden.then_some(&own), body);
                let total: u64 = counts.iter().product();
                let mut idx = vec![0u64; counts.len()];
                // One buffer for every copy's label (each then one shared
                // string, which its leaf and polyhedron keep).
                let mut l = String::with_capacity(base.len() + 4 * idx.len() + 2);
                for _ in 0..total {
                    let offset = idx
                        .iter()
                        .zip(steps)
                        .fold(Vec3::ZERO, |a, (&i, &s)| a + s * i as f64);
                    let shift = Affine::translate(offset).then(&world);
                    l.clear();
                    l.push_str(&base);
                    for (a, &i) in idx.iter().enumerate() {
                        l.push(if a == 0 { '[' } else { ',' });
                        push_decimal(&mut l, i);
                    }
                    l.push(']');
                    let label = Some(Arc::from(l.as_str()));
                    self.expand(body, &mut inner(ctx.prefix.clone(), label, shift), out)?;
                    // Odometer, last axis fastest.
                    for a in (0..idx.len()).rev() {
                        idx[a] += 1;
                        if idx[a] < counts[a] {
                            break;
                        }
                        idx[a] = 0;
                    }
                }
            }
            _ => out.push(Leaf {
                // (The label itself when there is no prefix: a grid's
                // million boxes, one string each, not two.)
                name: if ctx.prefix.is_empty() {
                    own
                } else {
                    format!("{}{own}", ctx.prefix).into()
                },
                object: obj,
                k,
                detail,
                placement: Placement::of(world),
                site: ctx.site.unwrap_or(&obj.at),
            }),
        }
        Ok(())
    }
}

/// Appends `i` in decimal, as `write!(s, "{i}")` does (a grid's indices,
/// a million times for a million boxes: without the formatter).
pub(crate) fn push_decimal(s: &mut String, mut i: u64) {
    let mut digits = [0u8; 20];
    let mut n = digits.len();
    loop {
        n -= 1;
        digits[n] = b'0' + (i % 10) as u8;
        i /= 10;
        if i == 0 {
            break;
        }
    }
    for &d in &digits[n..] {
        s.push(d as char);
    }
}

/// A repeat's or grid's label: its label override (`over`), else its own
/// name, else its body's label.
fn repeat_label(obj: &Object, over: Option<&Arc<str>>, body: &Object) -> String {
    over.map(|s| s.to_string())
        .or_else(|| obj.name.clone())
        .unwrap_or_else(|| copy_label(body))
}

/// The label copies of `obj` are named after: a generator without a name
/// passes its body's.
fn copy_label(obj: &Object) -> String {
    match (&obj.name, &obj.shape) {
        (None, Shape::Repeat { body, .. } | Shape::Grid { body, .. }) => copy_label(body),
        _ => label(obj),
    }
}

struct Ctx<'a> {
    prefix: String,
    label: Option<Arc<str>>,
    outer: Affine,
    k: f64,
    detail: Detail,
    over_k: Option<f64>,
    over_detail: Option<Detail>,
    /// The outermost `use` above, if any (see [`Leaf::site`]).
    site: Option<&'a Location>,
}

fn check_detail(d: Detail) -> std::result::Result<(), String> {
    match d {
        Detail::Auto => Ok(()),
        Detail::Fixed { around, bands } => {
            if around < 3 {
                return Err(format!(
                    "detail {around}: a curved primitive needs at least 3 facets around"
                ));
            }
            if let Some(b) = bands {
                if b < 2 {
                    return Err(format!(
                        "detail {around} {b}: a sphere needs at least 2 bands"
                    ));
                }
            }
            Ok(())
        }
    }
}

fn add(a: Counts, b: Counts) -> Option<Counts> {
    Some((a.0.checked_add(b.0)?, a.1.checked_add(b.1)?))
}

fn mul(a: Counts, n: u64) -> Option<Counts> {
    Some((a.0.checked_mul(n)?, a.1.checked_mul(n)?))
}

fn too_large(obj: &Object) -> Error {
    let name = label(obj);
    err(
        ErrorKind::TooLarge,
        obj,
        &name,
        "the scene expands to more polyhedra or vertices than can be counted",
    )
}

fn check_limits(obj: &Object, c: Counts) -> Result<()> {
    if c.0 > MAX_POLYHEDRA || c.1 > MAX_VERTICES {
        let name = label(obj);
        return Err(err(
            ErrorKind::TooLarge,
            obj,
            &name,
            format!(
                "expands to {} polyhedra with at least {} vertices; the limits are {MAX_POLYHEDRA} polyhedra and {MAX_VERTICES} vertices",
                c.0, c.1
            ),
        ));
    }
    Ok(())
}

fn per_polyhedron(obj: &Object, name: &str, v: u64) -> Result<()> {
    if v > MAX_POLYHEDRON_VERTICES {
        return Err(err(
            ErrorKind::TooLarge,
            obj,
            name,
            format!("has {v} vertices; one polyhedron may have at most {MAX_POLYHEDRON_VERTICES}"),
        ));
    }
    Ok(())
}
