//! CBOR encoding and the decoding that never panics.
//!
//! Every message is a serde struct encoded with ciborium as a CBOR map with
//! string keys (what Python's `cbor2.loads` turns into a `dict`). Decoding
//! checks, in order: the size limit, well-formed CBOR with nothing after it,
//! the `version` field, the shape (field names and types), and that every
//! float is finite. The first failed check is the error, naming the message
//! type and, where one is to blame, the field.

use super::counters::DropReason;
use ciborium::Value;
use mission_kit::geometry::Vec2;
use mission_kit::pose::Pose;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Payloads larger than this are refused before any parsing (4 MiB; zenoh's
/// low-latency transport does not fragment past 64 KiB anyway).
pub const MAX_PAYLOAD_BYTES: usize = 4 << 20;

/// Payloads up to this size that fail to decode are parsed a second time
/// to find the field to blame; larger ones are reported without a field,
/// so a hostile payload cannot make the diagnosis allocate much.
const DIAGNOSE_LIMIT: usize = 64 << 10;

/// Why a payload could not be decoded.
///
/// The variants are the drop reasons of [`DecodeCounters`](super::DecodeCounters)
/// (see [`DecodeError::reason`]); each carries the message type and, where
/// one is to blame, the field, so a log line says what to fix on the sender.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("{schema}: payload of {len} bytes exceeds the limit of {max} bytes")]
    TooLarge {
        schema: &'static str,
        len: usize,
        max: usize,
    },
    /// Not one well-formed CBOR item: truncated, garbage, nested too deep,
    /// or followed by extra bytes.
    #[error("{schema}: not a well-formed CBOR item: {detail}")]
    Malformed {
        schema: &'static str,
        detail: String,
    },
    /// Well-formed CBOR, but not this message: not a map, a missing field,
    /// a field of the wrong type, an unknown enum variant.
    #[error("{schema}: {}{detail}", field.as_ref().map(|f| format!("field `{f}`: ")).unwrap_or_default())]
    WrongShape {
        schema: &'static str,
        field: Option<String>,
        detail: String,
    },
    #[error(
        "{schema}: version {found} is not supported (this build reads versions 1 to {supported})"
    )]
    UnsupportedVersion {
        schema: &'static str,
        found: u64,
        supported: u16,
    },
    #[error("{schema}: field `{field}` is not a finite number")]
    NonFinite { schema: &'static str, field: String },
    /// A finite number no robot can have (see [`MAX_COORDINATE`],
    /// [`MAX_SPEED`], [`MAX_TIME`]).
    #[error("{schema}: field `{field}` is out of range ({limit})")]
    OutOfRange {
        schema: &'static str,
        field: String,
        limit: &'static str,
    },
    /// The zenoh encoding's schema names another message or a newer version.
    #[error("expected schema {expected}, the payload is tagged {found:?}")]
    WrongSchema { expected: String, found: String },
}

impl DecodeError {
    /// The counter this error is counted under.
    pub fn reason(&self) -> DropReason {
        match self {
            DecodeError::TooLarge { .. } => DropReason::TooLarge,
            DecodeError::Malformed { .. } => DropReason::Malformed,
            DecodeError::WrongShape { .. } => DropReason::WrongShape,
            DecodeError::UnsupportedVersion { .. } => DropReason::UnsupportedVersion,
            DecodeError::NonFinite { .. } => DropReason::NonFinite,
            DecodeError::OutOfRange { .. } => DropReason::OutOfRange,
            DecodeError::WrongSchema { .. } => DropReason::WrongSchema,
        }
    }
}

/// A message of the wire protocol: its schema name, its version, and the
/// checks a decoded value must pass.
///
/// Implementors derive `Serialize`/`Deserialize` (with plain field names)
/// and `Default` (the default carries `version: VERSION`; decoding uses it
/// as a template to find the field to blame for a shape error).
pub trait WireMessage: Serialize + DeserializeOwned + Default {
    /// `baton.<Type>`, e.g. `baton.AgentState`.
    const SCHEMA: &'static str;
    /// The newest version this build writes and reads.
    const VERSION: u16;

    /// The `version` field of this value.
    fn version(&self) -> u16;

    /// The path of the first float that is NaN or infinite (e.g.
    /// `relayed[2].position`), or `None` when all are finite.
    fn non_finite_field(&self) -> Option<String>;

    /// The first finite value no robot can have (a coordinate beyond
    /// [`MAX_COORDINATE`], a speed beyond [`MAX_SPEED`], a time outside
    /// [0, [`MAX_TIME`]]) and the limit it breaks; checked after
    /// [`non_finite_field`](Self::non_finite_field). Messages without such
    /// fields keep the default (`None`).
    fn out_of_range_field(&self) -> Option<(String, &'static str)> {
        None
    }

    /// `baton.<Type>/v<N>`: the schema for
    /// `Encoding::APPLICATION_CBOR.with_schema(..)`.
    fn schema_string() -> String {
        format!("{}/v{}", Self::SCHEMA, Self::VERSION)
    }

    /// Whether a payload tagged with `schema` (as attached by a sender) is
    /// this message in a version this build reads.
    fn check_schema(schema: &str) -> Result<(), DecodeError> {
        let version = schema
            .strip_prefix(Self::SCHEMA)
            .and_then(|s| s.strip_prefix("/v"))
            .and_then(|v| v.parse::<u16>().ok());
        match version {
            Some(v) if (1..=Self::VERSION).contains(&v) => Ok(()),
            _ => Err(DecodeError::WrongSchema {
                expected: Self::schema_string(),
                found: schema.to_owned(),
            }),
        }
    }

    /// The CBOR bytes of this value.
    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(128);
        // Writing into a Vec cannot fail, and every message type is plain
        // data (string keys, no u128), which ciborium always serializes.
        ciborium::into_writer(self, &mut out).expect("CBOR encoding of a wire message");
        out
    }

    /// The checks [`decode`](Self::decode) runs on a parsed value: version,
    /// finite floats, values in range. A sender may call it before
    /// publishing.
    fn check(&self) -> Result<(), DecodeError> {
        check_version::<Self>(u64::from(self.version()))?;
        if let Some(field) = self.non_finite_field() {
            return Err(DecodeError::NonFinite {
                schema: Self::SCHEMA,
                field,
            });
        }
        match self.out_of_range_field() {
            Some((field, limit)) => Err(DecodeError::OutOfRange {
                schema: Self::SCHEMA,
                field,
                limit,
            }),
            None => Ok(()),
        }
    }

    /// Decodes one payload. Never panics: anything but a valid message of a
    /// supported version with finite floats is an error.
    fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        if bytes.len() > MAX_PAYLOAD_BYTES {
            return Err(DecodeError::TooLarge {
                schema: Self::SCHEMA,
                len: bytes.len(),
                max: MAX_PAYLOAD_BYTES,
            });
        }
        match read_one::<Self>(bytes) {
            Ok(msg) => msg.check().map(|()| msg),
            Err(ciborium::de::Error::Semantic(_, detail)) => Err(diagnose::<Self>(bytes, detail)),
            Err(e) => Err(malformed::<Self>(e)),
        }
    }
}

/// Reads exactly one CBOR item; trailing bytes are a syntax error.
fn read_one<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ciborium::de::Error<std::io::Error>> {
    let mut rest = bytes;
    let value = ciborium::from_reader(&mut rest)?;
    if rest.is_empty() {
        Ok(value)
    } else {
        Err(ciborium::de::Error::Syntax(bytes.len() - rest.len()))
    }
}

fn malformed<T: WireMessage>(e: ciborium::de::Error<std::io::Error>) -> DecodeError {
    use ciborium::de::Error;
    let detail = match e {
        Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "the payload ends early (truncated)".to_owned()
        }
        Error::Io(io) => format!("read error: {io}"),
        Error::Syntax(at) => format!("invalid or unexpected bytes at offset {at}"),
        Error::Semantic(_, detail) => detail,
        Error::RecursionLimitExceeded => "nested too deeply".to_owned(),
    };
    DecodeError::Malformed {
        schema: T::SCHEMA,
        detail,
    }
}

fn check_version<T: WireMessage>(found: u64) -> Result<(), DecodeError> {
    if (1..=u64::from(T::VERSION)).contains(&found) {
        Ok(())
    } else {
        Err(DecodeError::UnsupportedVersion {
            schema: T::SCHEMA,
            found,
            supported: T::VERSION,
        })
    }
}

/// Explains a shape error: parses the payload as a generic CBOR value,
/// checks the version first (a newer sender's layout is not a shape error),
/// then puts each received field alone into the default message and tries
/// to decode that, so the first field that fails on its own is named.
fn diagnose<T: WireMessage>(bytes: &[u8], detail: String) -> DecodeError {
    let shape = |field: Option<&str>, detail: String| DecodeError::WrongShape {
        schema: T::SCHEMA,
        field: field.map(str::to_owned),
        detail,
    };
    if bytes.len() > DIAGNOSE_LIMIT {
        return shape(None, detail);
    }
    let entries = match read_one::<Value>(bytes) {
        Ok(Value::Map(entries)) => entries,
        Ok(other) => return shape(None, format!("expected a map, found {}", kind(&other))),
        Err(e) => return malformed::<T>(e),
    };
    let field = |name: &str| {
        entries
            .iter()
            .find(|(k, _)| k.as_text() == Some(name))
            .map(|(_, v)| v)
    };
    match field("version") {
        None => return shape(Some("version"), "missing".to_owned()),
        Some(Value::Integer(v)) => {
            let v = u64::try_from(i128::from(*v)).unwrap_or(0);
            if let Err(e) = check_version::<T>(v) {
                return e;
            }
        }
        Some(other) => {
            return shape(
                Some("version"),
                format!("expected an integer, found {}", kind(other)),
            );
        }
    }
    let Ok(Value::Map(template)) = Value::serialized(&T::default()) else {
        return shape(None, detail);
    };
    for (i, (name, _)) in template.iter().enumerate() {
        let Some(name) = name.as_text() else { continue };
        let mut probe = template.clone();
        let received = field(name);
        match received {
            Some(v) => probe[i].1 = v.clone(),
            None => {
                probe.remove(i);
            }
        }
        if let Err(ciborium::value::Error::Custom(why)) = Value::Map(probe).deserialized::<T>() {
            let why = match received {
                None => "missing".to_owned(),
                Some(_) => why.replace("(big)int", "integer"),
            };
            return shape(Some(name), why);
        }
    }
    shape(None, detail)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Integer(_) => "an integer",
        Value::Bytes(_) => "a byte string",
        Value::Float(_) => "a float",
        Value::Text(_) => "a text string",
        Value::Bool(_) => "a boolean",
        Value::Null => "null",
        Value::Tag(..) => "a tagged item",
        Value::Array(_) => "an array",
        Value::Map(_) => "a map",
        _ => "an unknown item",
    }
}

/// Helpers for [`WireMessage::non_finite_field`].
/// No coordinate of a robot, pose or fact is farther from the origin than
/// this (m): 100 km, far beyond any arena, far below where f64 steps get
/// coarse or a squared distance overflows.
pub const MAX_COORDINATE: f64 = 1.0e5;
/// No velocity component is faster than this (m/s).
pub const MAX_SPEED: f64 = 100.0;
/// No mission time is later than this (s): about 31 years.
pub const MAX_TIME: f64 = 1.0e9;

pub(crate) const COORDINATE_LIMIT: &str = "|coordinate| <= 1e5 m";
pub(crate) const SPEED_LIMIT: &str = "|speed| <= 100 m/s";
pub(crate) const TIME_LIMIT: &str = "0 <= time <= 1e9 s";
/// No turn rate is faster than this (rad/s).
pub const MAX_TURN_RATE: f64 = 1.0e3;
pub(crate) const TURN_LIMIT: &str = "|omega| <= 1e3 rad/s";

pub(crate) fn vec2_within(v: &Vec2, max: f64) -> bool {
    v.x.abs() <= max && v.y.abs() <= max
}

pub(crate) fn time_within(t: f64) -> bool {
    (0.0..=MAX_TIME).contains(&t)
}

/// The first `(name, in range, limit)` that is out of range.
pub(crate) fn first_out_of_range<'a>(
    checks: impl IntoIterator<Item = (&'a str, bool, &'static str)>,
) -> Option<(String, &'static str)> {
    checks
        .into_iter()
        .find(|(_, ok, _)| !ok)
        .map(|(name, _, limit)| (name.to_owned(), limit))
}

pub(crate) fn vec2_finite(v: &Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

pub(crate) fn pose_finite(p: &Pose) -> bool {
    vec2_finite(&p.position) && p.heading.is_finite()
}

/// The first name whose check failed, for `non_finite_field`.
pub(crate) fn first_bad<'a>(checks: impl IntoIterator<Item = (&'a str, bool)>) -> Option<String> {
    checks
        .into_iter()
        .find(|(_, ok)| !ok)
        .map(|(name, _)| name.to_owned())
}

/// The first element of a list whose float check fails, as `list[i].field`.
pub(crate) fn first_bad_item<T>(
    list: &str,
    items: &[T],
    check: impl Fn(&T) -> Option<&'static str>,
) -> Option<String> {
    items
        .iter()
        .enumerate()
        .find_map(|(i, item)| check(item).map(|f| format!("{list}[{i}].{f}")))
}
