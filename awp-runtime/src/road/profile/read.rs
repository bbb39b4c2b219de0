//! Reading a [`ProfileSpec`] from JSON: the `type` tag first, then that
//! type's own struct, so that an error names the key below the tag
//! (serde's internally tagged enums lose it) and what was expected. Each
//! type's keys are declared once, as the fields of its struct.

use serde::de::{self, DeserializeOwned, Deserializer};
use serde::Deserialize;
use serde_json::Value;

use super::{AnalyticProfile, ProfileSpec};

/// Reads one profile type's keys (the object without its `type`), named
/// `ty` in messages.
pub type Reader = fn(&Value, &str) -> Result<ProfileSpec, String>;

/// A flat road has no keys.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Flat {}

fn analytic<T: DeserializeOwned>(
    v: &Value,
    ty: &str,
    variant: fn(T) -> AnalyticProfile,
) -> Result<ProfileSpec, String> {
    keys(v, ty).map(|t| ProfileSpec::Analytic(variant(t)))
}

/// Every profile type by its `type` tag, and how to read it.
pub const PROFILE_TYPES: &[(&str, Reader)] = &[
    ("flat", |v, ty| {
        analytic(v, ty, |Flat {}| AnalyticProfile::Flat)
    }),
    ("curb", |v, ty| analytic(v, ty, AnalyticProfile::Curb)),
    ("bump", |v, ty| analytic(v, ty, AnalyticProfile::Bump)),
    ("pothole", |v, ty| analytic(v, ty, AnalyticProfile::Pothole)),
    ("step", |v, ty| analytic(v, ty, AnalyticProfile::Step)),
    ("ramp", |v, ty| analytic(v, ty, AnalyticProfile::Ramp)),
    ("measured", |v, ty| keys(v, ty).map(ProfileSpec::Measured)),
    ("iso8608", |v, ty| keys(v, ty).map(ProfileSpec::Iso8608)),
];

impl<'de> Deserialize<'de> for ProfileSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<ProfileSpec, D::Error> {
        read(Value::deserialize(d)?).map_err(de::Error::custom)
    }
}

/// How a JSON value is named in a message.
fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("boolean `{b}`"),
        Value::Number(n) => format!("number {n}"),
        Value::String(s) => format!("string \"{s}\""),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
    }
}

fn read(mut v: Value) -> Result<ProfileSpec, String> {
    let Value::Object(obj) = &mut v else {
        return Err(format!(
            "invalid type: {}, expected a road profile object",
            describe(&v)
        ));
    };
    let names: Vec<&str> = PROFILE_TYPES.iter().map(|(n, _)| *n).collect();
    let ty = match obj.shift_remove("type") {
        Some(Value::String(t)) => t,
        Some(other) => {
            return Err(format!(
                "`type`: invalid type: {}, expected one of {}",
                describe(&other),
                names.join(", ")
            ))
        }
        None => return Err(format!("missing field `type`: one of {}", names.join(", "))),
    };
    let Some((_, reader)) = PROFILE_TYPES.iter().find(|(n, _)| *n == ty) else {
        return Err(format!(
            "`type`: unknown road profile `{ty}`, expected one of {}",
            names.join(", ")
        ));
    };
    reader(&v, &ty)
}

/// Reads the keys of a `ty` profile into its struct `T`: an unknown key
/// is named with the known ones, a wrong value with its key, a missing
/// key with the type.
fn keys<T: DeserializeOwned>(v: &Value, ty: &str) -> Result<T, String> {
    let fields = fields_of::<T>();
    if let Value::Object(obj) = v {
        if let Some(k) = obj.keys().find(|k| !fields.contains(&k.as_str())) {
            let expected = if fields.is_empty() {
                "none".to_string()
            } else {
                fields.join(", ")
            };
            return Err(format!(
                "`{k}`: unknown field for a `{ty}` profile, expected {expected}"
            ));
        }
    }
    serde_path_to_error::deserialize(v).map_err(|e| {
        let inner = e.inner().to_string();
        match e.path().to_string().as_str() {
            "." if inner.starts_with("missing field") => format!("{inner} of a `{ty}` profile"),
            "." => inner,
            path => format!("`{path}`: {inner}"),
        }
    })
}

/// The keys serde reads for struct `T`, as its derived `Deserialize`
/// declares them.
fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Fields(&mut fields));
    fields
}

/// A deserializer that only records the field names a struct asks for.
struct Fields<'a>(&'a mut &'static [&'static str]);

impl<'de> Deserializer<'de> for Fields<'_> {
    type Error = de::value::Error;

    fn deserialize_any<V: de::Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("not a struct"))
    }

    fn deserialize_struct<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Self::Error> {
        *self.0 = fields;
        Err(de::Error::custom("fields recorded"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map enum identifier ignored_any
    }
}
