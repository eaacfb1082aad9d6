//! Strict deserializers for the scenario format, with errors in the user's words.
//!
//! serde's own impls accept more than the format allows (a fixed-size array is read from
//! the first N elements of a longer array, a struct from an array of its values) and say
//! what is wrong in Rust's terms (`expected usize`). These replace them for every array,
//! table and integer of a scenario file:
//!
//! - [`numbers`]: exactly N numbers, `expected 6 numbers (x, y, psi, u, v, r), got 7`;
//! - [`table`] / [`tables`]: a table (or an array of tables) and nothing else;
//! - [`whole`]: a non-negative whole number, `expected <what>, got "50"`.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{
    self, Deserialize, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor,
};

/// A short description of an unexpected TOML value, for `got ...`.
fn got(u: de::Unexpected<'_>) -> String {
    match u {
        de::Unexpected::Str(s) => format!("the string {s:?}"),
        de::Unexpected::Seq => "an array".into(),
        de::Unexpected::Map => "a table".into(),
        de::Unexpected::Bool(b) => format!("{b}"),
        de::Unexpected::Float(f) => format!("{f:?}"),
        de::Unexpected::Signed(i) => format!("{i}"),
        de::Unexpected::Unsigned(i) => format!("{i}"),
        other => other.to_string(),
    }
}

/// A number (an integer is taken as a float).
struct Number;

impl<'de> Visitor<'de> for Number {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        Err(E::custom(format!(
            "expected a number, got {}",
            got(de::Unexpected::Str(v))
        )))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<f64, E> {
        Err(E::custom(format!("expected a number, got {v}")))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<f64, A::Error> {
        Err(de::Error::custom("expected a number, got an array"))
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<f64, A::Error> {
        Err(de::Error::custom("expected a number, got a table"))
    }
}

impl<'de> DeserializeSeed<'de> for Number {
    type Value = f64;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<f64, D::Error> {
        d.deserialize_any(self)
    }
}

/// Exactly `N` numbers whose meanings `labels` lists.
struct Numbers<const N: usize> {
    labels: &'static str,
}

impl<const N: usize> Numbers<N> {
    fn rule(&self) -> String {
        let s = if N == 1 { "" } else { "s" };
        format!("expected {N} number{s} ({})", self.labels)
    }
}

impl<'de, const N: usize> Visitor<'de> for Numbers<N> {
    type Value = [f64; N];

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of {N} numbers ({})", self.labels)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut out = [0.0; N];
        let mut n = 0usize;
        while n < N {
            match seq.next_element_seed(Number)? {
                Some(v) => out[n] = v,
                None => break,
            }
            n += 1;
        }
        if n == N {
            while seq.next_element::<IgnoredAny>()?.is_some() {
                n += 1;
            }
        }
        if n == N {
            Ok(out)
        } else {
            Err(de::Error::custom(format!("{}, got {n}", self.rule())))
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Err(E::custom(format!(
            "{}, got the single number {}",
            self.rule(),
            got(de::Unexpected::Float(v))
        )))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Err(E::custom(format!(
            "{}, got the single number {v}",
            self.rule()
        )))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Err(E::custom(format!(
            "{}, got the single number {v}",
            self.rule()
        )))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
        Err(E::custom(format!("{}, got {v}", self.rule())))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Err(E::custom(format!(
            "{}, got {}",
            self.rule(),
            got(de::Unexpected::Str(v))
        )))
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
        Err(de::Error::custom(format!("{}, got a table", self.rule())))
    }
}

/// Reads exactly `N` numbers; `labels` names them for the error message
/// (`expected 6 numbers (x, y, psi, u, v, r), got 7`).
///
/// # Errors
/// Too few or too many values, or a value that is not a number.
pub(crate) fn numbers<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
    labels: &'static str,
) -> Result<[f64; N], D::Error> {
    d.deserialize_seq(Numbers::<N> { labels })
}

/// Defines `pub(crate) fn $name(d) -> [f64; $n]` reading exactly `$n` numbers named
/// `$labels`, for `#[serde(deserialize_with = ...)]`.
macro_rules! numbers_fn {
    ($(#[$doc:meta])* $name:ident, $n:literal, $labels:literal) => {
        $(#[$doc])*
        pub(crate) fn $name<'de, D: serde::Deserializer<'de>>(
            d: D,
        ) -> Result<[f64; $n], D::Error> {
            $crate::de::numbers::<D, $n>(d, $labels)
        }
    };
}

numbers_fn!(
    /// A state: x, y, psi, u, v, r.
    state,
    6,
    "x, y, psi, u, v, r"
);
numbers_fn!(
    /// A range: lower, upper.
    range,
    2,
    "lower, upper"
);
numbers_fn!(
    /// A thrust vector: Tu, Tv, Tr.
    thrust,
    3,
    "Tu, Tv, Tr"
);
numbers_fn!(
    /// A point: x, y.
    point,
    2,
    "x, y"
);
numbers_fn!(
    /// Semi-axes: a, b.
    semi_axes,
    2,
    "a along x, b along y"
);
numbers_fn!(
    /// A world-frame vector: east, north.
    east_north,
    2,
    "east, north"
);
numbers_fn!(
    /// Gains per axis: surge, sway, yaw.
    gains,
    3,
    "surge, sway, yaw"
);

/// A struct that a scenario file gives as a TOML table.
pub(crate) trait Table {
    /// Its keys, for `must be a table with keys ...`.
    const KEYS: &'static str;
}

/// Visitor of [`table`]: a table, forwarded to `T`'s own `Deserialize`.
struct TableOf<T>(PhantomData<T>);

impl<T: Table> TableOf<T> {
    fn fail(&self, what: &str) -> String {
        format!("must be a table with keys {}, got {what}", T::KEYS)
    }
}

impl<'de, T: Table + Deserialize<'de>> Visitor<'de> for TableOf<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a table with keys {}", T::KEYS)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(de::value::MapAccessDeserializer::new(map))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<T, A::Error> {
        Err(de::Error::custom(self.fail("an array")))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
        Err(E::custom(self.fail(&got(de::Unexpected::Str(v)))))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("{v}"))))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v:?}"))))
    }
}

/// [`table`] as a seed, for the elements of [`tables`].
struct TableSeed<T>(PhantomData<T>);

impl<'de, T: Table + Deserialize<'de>> DeserializeSeed<'de> for TableSeed<T> {
    type Value = T;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<T, D::Error> {
        d.deserialize_map(TableOf::<T>(PhantomData))
    }
}

/// Reads a table (and only a table: serde would also read a struct from an array of its
/// values).
///
/// # Errors
/// A value that is not a table, and the table's own errors.
pub(crate) fn table<'de, D: Deserializer<'de>, T: Table + Deserialize<'de>>(
    d: D,
) -> Result<T, D::Error> {
    d.deserialize_map(TableOf::<T>(PhantomData))
}

/// Visitor of [`tables`].
struct TablesOf<T>(PhantomData<T>);

impl<T: Table> TablesOf<T> {
    fn fail(&self, what: &str) -> String {
        format!(
            "must be an array of tables, each with keys {}, got {what}",
            T::KEYS
        )
    }
}

impl<'de, T: Table + Deserialize<'de>> Visitor<'de> for TablesOf<T> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of tables, each with keys {}", T::KEYS)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        let mut out = Vec::new();
        while let Some(t) = seq.next_element_seed(TableSeed::<T>(PhantomData))? {
            out.push(t);
        }
        Ok(out)
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Vec<T>, A::Error> {
        Err(de::Error::custom(self.fail("a single table")))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Vec<T>, E> {
        Err(E::custom(self.fail(&got(de::Unexpected::Str(v)))))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Vec<T>, E> {
        Err(E::custom(self.fail(&format!("{v}"))))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Vec<T>, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Vec<T>, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Vec<T>, E> {
        Err(E::custom(self.fail(&format!("the number {v:?}"))))
    }
}

/// Reads an array of tables (`[[obstacles]]` entries).
///
/// # Errors
/// A value that is not an array, an element that is not a table, and the tables' own
/// errors.
pub(crate) fn tables<'de, D: Deserializer<'de>, T: Table + Deserialize<'de>>(
    d: D,
) -> Result<Vec<T>, D::Error> {
    d.deserialize_seq(TablesOf::<T>(PhantomData))
}

/// Visitor of [`whole`], for an unsigned integer type `T` (`usize` counts, `u64` seeds).
struct Whole<T> {
    rule: &'static str,
    out: PhantomData<T>,
}

impl<T> Whole<T> {
    fn fail(&self, what: &str) -> String {
        format!("expected {}, got {what}", self.rule)
    }
}

impl<'de, T: TryFrom<i64> + TryFrom<u64>> Visitor<'de> for Whole<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.rule)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        T::try_from(v).map_err(|_| E::custom(self.fail(&v.to_string())))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        T::try_from(v).map_err(|_| E::custom(self.fail(&v.to_string())))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("{v:?}"))))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
        Err(E::custom(self.fail(&got(de::Unexpected::Str(v)))))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<T, E> {
        Err(E::custom(self.fail(&v.to_string())))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<T, A::Error> {
        Err(de::Error::custom(self.fail("an array")))
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<T, A::Error> {
        Err(de::Error::custom(self.fail("a table")))
    }
}

/// Reads a non-negative whole number (a `usize` count or a `u64` seed); `rule` says what it
/// counts and its range for the error message
/// (`expected a whole number of LG points in 2..=400, got "50"`).
///
/// # Errors
/// A negative number, a fraction, a number too large for `T`, or a value that is not a
/// number.
pub(crate) fn whole<'de, D: Deserializer<'de>, T: TryFrom<i64> + TryFrom<u64>>(
    d: D,
    rule: &'static str,
) -> Result<T, D::Error> {
    d.deserialize_any(Whole {
        rule,
        out: PhantomData,
    })
}

/// Visitor of [`name_of`].
struct NameOf<T> {
    rule: &'static str,
    parse: fn(&str) -> Option<T>,
}

impl<T> NameOf<T> {
    fn fail(&self, what: &str) -> String {
        format!("expected {}, got {what}", self.rule)
    }
}

impl<'de, T> Visitor<'de> for NameOf<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.rule)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
        (self.parse)(v).ok_or_else(|| E::custom(self.fail(&got(de::Unexpected::Str(v)))))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v}"))))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        Err(E::custom(self.fail(&format!("the number {v:?}"))))
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<T, E> {
        Err(E::custom(self.fail(&v.to_string())))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<T, A::Error> {
        Err(de::Error::custom(self.fail("an array")))
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<T, A::Error> {
        Err(de::Error::custom(self.fail("a table")))
    }
}

/// Reads one of a fixed set of names (a string that `parse` knows); `rule` lists the names
/// for the error message (`expected one of "sqp", "ipm", got the string "bogus"`).
///
/// # Errors
/// A string `parse` does not know, or a value that is not a string.
pub(crate) fn name_of<'de, D: Deserializer<'de>, T>(
    d: D,
    rule: &'static str,
    parse: fn(&str) -> Option<T>,
) -> Result<T, D::Error> {
    d.deserialize_any(NameOf { rule, parse })
}

/// The P-criterion's exponent: a whole number (evenness and range are validated with the
/// scenario, which names the obstacle).
pub(crate) fn exponent<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    whole(d, "a whole number p (even, 2..=12)")
}

/// An optional world-frame vector (east, north): present means given.
pub(crate) fn opt_east_north<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<[f64; 2]>, D::Error> {
    east_north(d).map(Some)
}

impl<'de, const N: usize> DeserializeSeed<'de> for Numbers<N> {
    type Value = [f64; N];

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[f64; N], D::Error> {
        d.deserialize_any(self)
    }
}

/// Visitor of [`waypoints`].
struct Waypoints;

impl<'de> Visitor<'de> for Waypoints {
    type Value = Vec<[f64; 3]>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of waypoints [t_s, x, y]")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(w) = seq.next_element_seed(Numbers::<3> {
            labels: "t_s, x, y",
        })? {
            out.push(w);
        }
        Ok(out)
    }
}

/// Reads an array of waypoints, each exactly three numbers `[t_s, x, y]`.
///
/// # Errors
/// A value that is not an array, or a waypoint that is not three numbers.
pub(crate) fn waypoints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 3]>, D::Error> {
    d.deserialize_seq(Waypoints)
}

/// An optional table (a `[table.sub]` of the format): present means given, and then it must
/// be a table ([`table`]).
///
/// # Errors
/// As [`table`].
pub(crate) fn opt_table<'de, D: Deserializer<'de>, T: Table + Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    table(d).map(Some)
}
