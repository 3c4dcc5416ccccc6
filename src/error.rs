//! The library's typed errors. Every message is one line that names the thing that is
//! wrong (model, parameter, file, field) and what was expected, so a caller can print it as
//! is. Each variant belongs to one [`ErrorKind`]; the command-line tool turns kinds into exit
//! codes and the Python module into exception classes, so a new variant must say its kind.
//!
//! Messages name the library's own parameters (`subsample`, `bits`), never a command-line
//! flag: the CLI translates names to flags where it prints them. Anything echoed from the
//! input goes through [`excerpt`], so a hostile file cannot make a message unbounded.

use std::path::PathBuf;

/// What sort of problem an [`Error`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A value handed to the library cannot be used: an unknown model, variant or parameter,
    /// a parameter out of its range, a function argument outside what it accepts.
    Argument,
    /// Data read from a file or given as samples is malformed, inconsistent or not finite.
    Data,
    /// A size taken from a file header or an argument is over a documented limit.
    Limit,
    /// The operating system could not read or write a file.
    Io,
    /// An encoder (PNG, OpenEXR, JSON) could not produce its output.
    Encode,
    /// An optimizer failed, or no start produced a usable result.
    Solver,
}

/// Everything the library can refuse.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model name that is not in the registry.
    #[error("unknown model '{name}'; known models: {known}")]
    UnknownModel { name: String, known: String },

    /// A variant name the model does not have.
    #[error("model '{model}' has no variant '{variant}'; variants: {known}")]
    UnknownVariant {
        model: String,
        variant: String,
        known: String,
    },

    /// A `key=value` whose key the model does not take.
    #[error("model '{model}' has no parameter '{name}'; parameters: {known}")]
    UnknownParam {
        model: String,
        name: String,
        known: String,
    },

    /// A numeric parameter outside its documented range (or not finite).
    #[error("model '{model}': parameter {name} = {value} is outside its range [{min}, {max}]")]
    ParamOutOfRange {
        model: String,
        name: String,
        value: f64,
        min: f64,
        max: f64,
    },

    /// A parameter whose text could not be read, or a discrete choice that is not offered.
    #[error("model '{model}': parameter {name}: {message}")]
    InvalidParam {
        model: String,
        name: String,
        message: String,
    },

    /// A parameter vector of the wrong length (the fitter's interface).
    #[error("model '{model}': expected {expected} parameter values, got {got}")]
    ParamCount {
        model: String,
        expected: usize,
        got: usize,
    },

    /// An argument of a library function that it cannot use. `param` is the library's name
    /// for the argument (`subsample`, `bits`, `theta_i`); the CLI shows it as its flag.
    #[error("{param}: {message}")]
    InvalidArgument { param: String, message: String },

    /// Data that is not from a file (samples built in memory, a decoded table) is wrong;
    /// `what` names the data and the place in it (`samples[12].value`).
    #[error("{what}: {message}")]
    InvalidData { what: String, message: String },

    /// A file was read but its content is wrong; `location` is a line, a byte offset or a
    /// field path (`objects[2].material`).
    #[error("{}: {location}: {message}", path.display())]
    Format {
        path: PathBuf,
        location: String,
        message: String,
    },

    /// A size from a file header or an argument is over its limit. `param` names the
    /// library option that raises the limit (the CLI shows it as its flag).
    #[error("{what}: {requested} is over the limit of {limit} (raise it with {param})")]
    Limit {
        what: String,
        requested: u64,
        limit: u64,
        param: String,
    },

    /// A file could not be read or written; the operating system's error is the source.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// An encoder could not produce its output; `what` names the output (a path, or what
    /// was being encoded when it had none yet).
    #[error("{what}: could not encode {format}: {message}")]
    Encode {
        what: String,
        format: &'static str,
        message: String,
    },

    /// An optimizer failed or found nothing usable; `what` names the fit (the model).
    #[error("{what}: {message}")]
    Solver { what: String, message: String },

    /// An operation would lose data (a conversion that leaves samples behind) and was not
    /// told it may; `message` says how much and why, `remedies` the options that allow it.
    #[error("{what}: {message}; to go ahead: {}", Remedy::list(remedies, |r| r.library_name()))]
    Lossy {
        what: String,
        message: String,
        remedies: Vec<Remedy>,
    },
}

/// A library option that lets a refused operation go ahead, as [`Error::Lossy`] lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remedy {
    /// The library's option name (`gamut`, `allow_drop`; the CLI shows its flag).
    pub param: String,
    /// The value to set, for an option that is not a switch (`clamp`).
    pub value: Option<String>,
    /// What it does (`sets negative channels to 0`).
    pub effect: String,
}

impl Remedy {
    /// `gamut = clamp` or `allow_drop`.
    #[must_use]
    pub fn library_name(&self) -> String {
        match &self.value {
            Some(v) => format!("{} = {v}", self.param),
            None => self.param.clone(),
        }
    }

    /// The remedies as `name (effect) or name (effect)`, each named by `name`.
    pub fn list(remedies: &[Remedy], name: impl Fn(&Remedy) -> String) -> String {
        remedies
            .iter()
            .map(|r| format!("{} ({})", name(r), r.effect))
            .collect::<Vec<_>>()
            .join(" or ")
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Wraps an I/O error with the file it happened on.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// A bad argument of a library function, named by the library's parameter name.
    pub fn argument(param: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidArgument {
            param: param.into(),
            message: message.into(),
        }
    }

    /// Bad content of a file at `location` (line, offset or field path).
    pub fn format(
        path: impl Into<PathBuf>,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Format {
            path: path.into(),
            location: location.into(),
            message: message.into(),
        }
    }

    /// Bad data that did not come from a file.
    pub fn data(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidData {
            what: what.into(),
            message: message.into(),
        }
    }

    /// An optimizer failure.
    pub fn solver(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Solver {
            what: what.into(),
            message: message.into(),
        }
    }

    /// An encoder failure.
    pub fn encode(what: impl Into<String>, format: &'static str, message: impl ToString) -> Self {
        Error::Encode {
            what: what.into(),
            format,
            message: message.to_string(),
        }
    }

    /// Checks `requested <= limit`, or returns a [`Error::Limit`] naming `param`.
    pub fn check_limit(what: &str, requested: u64, limit: u64, param: &str) -> Result<()> {
        if requested <= limit {
            Ok(())
        } else {
            Err(Error::Limit {
                what: what.to_string(),
                requested,
                limit,
                param: param.to_string(),
            })
        }
    }

    /// The kind of problem this is.
    #[must_use]
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::UnknownModel { .. }
            | Error::UnknownVariant { .. }
            | Error::UnknownParam { .. }
            | Error::ParamOutOfRange { .. }
            | Error::InvalidParam { .. }
            | Error::ParamCount { .. }
            | Error::InvalidArgument { .. } => ErrorKind::Argument,
            Error::InvalidData { .. } | Error::Format { .. } | Error::Lossy { .. } => {
                ErrorKind::Data
            }
            Error::Limit { .. } => ErrorKind::Limit,
            Error::Io { .. } => ErrorKind::Io,
            Error::Encode { .. } => ErrorKind::Encode,
            Error::Solver { .. } => ErrorKind::Solver,
        }
    }
}

/// How many characters of the input a message echoes at most.
pub const EXCERPT_CHARS: usize = 80;

/// `text` as a message may echo it: whole when it has at most [`EXCERPT_CHARS`]
/// characters, otherwise its start, "…" and the total length. Control characters (a line
/// break in a key would break the one-line rule) are shown escaped.
#[must_use]
pub fn excerpt(text: &str) -> String {
    let total = text.chars().count();
    let mut out = String::new();
    for c in text.chars().take(EXCERPT_CHARS) {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    if total > EXCERPT_CHARS {
        out.push_str(&format!("… ({total} characters)"));
    }
    out
}

/// A parser's message (serde's `unknown field `…`, expected one of …`) with every
/// back-quoted piece of the input in it cut to an [`excerpt`]; the parser's own words stay.
#[must_use]
pub fn excerpt_quoted(message: &str) -> String {
    let mut out = String::new();
    for (i, piece) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 {
            out.push_str(&excerpt(piece));
        } else {
            out.push_str(piece);
        }
    }
    excerpt_long(&out)
}

/// A list of values as a message may echo it: at most `max` items, then "… (N in all)".
#[must_use]
pub fn excerpt_list<T: std::fmt::Display>(items: &[T], max: usize) -> String {
    let shown: Vec<String> = items.iter().take(max).map(ToString::to_string).collect();
    let mut out = shown.join(", ");
    if items.len() > max {
        out.push_str(&format!(", … ({} in all)", items.len()));
    }
    excerpt_long(&out)
}

/// Like [`excerpt`] but for text the library composed (a list), allowing four lines' worth.
fn excerpt_long(text: &str) -> String {
    let total = text.chars().count();
    if total <= 4 * EXCERPT_CHARS {
        return text.to_string();
    }
    let head: String = text.chars().take(4 * EXCERPT_CHARS).collect();
    format!("{head}… ({total} characters)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_keeps_short_text_and_cuts_long_text() {
        assert_eq!(excerpt("ggx"), "ggx");
        let long = "x".repeat(10_000_000);
        let e = excerpt(&long);
        assert!(e.starts_with(&"x".repeat(EXCERPT_CHARS)), "{e}");
        assert!(e.ends_with("… (10000000 characters)"), "{e}");
        assert!(e.chars().count() < EXCERPT_CHARS + 30);
        assert_eq!(excerpt("a\nb"), "a\\nb");
    }

    #[test]
    fn excerpt_quoted_cuts_the_quoted_input_only() {
        let key = "k".repeat(10_000_000);
        let m = format!("unknown field `{key}`, expected `a` or `b` at line 1 column 9");
        let e = excerpt_quoted(&m);
        assert!(e.starts_with("unknown field `kkk"), "{e}");
        assert!(
            e.contains("… (10000000 characters)`, expected `a` or `b` at line 1"),
            "{e}"
        );
        assert!(e.len() < 200, "{e}");
    }

    #[test]
    fn excerpt_list_bounds_the_items() {
        let v: Vec<u32> = (0..255).collect();
        let e = excerpt_list(&v, 8);
        assert_eq!(e, "0, 1, 2, 3, 4, 5, 6, 7, … (255 in all)");
        assert_eq!(excerpt_list(&[1, 2], 8), "1, 2");
    }

    #[test]
    fn every_kind_has_a_variant() {
        let io = Error::io("a.csv", std::io::Error::other("disk full"));
        assert_eq!(io.kind(), ErrorKind::Io);
        assert!(
            std::error::Error::source(&io).is_some(),
            "Io keeps its source"
        );
        assert_eq!(io.to_string(), "a.csv: disk full");
        assert_eq!(Error::argument("bits", "x").kind(), ErrorKind::Argument);
        assert_eq!(
            Error::format("a.csv", "line 3", "x").kind(),
            ErrorKind::Data
        );
        assert_eq!(Error::data("samples", "x").kind(), ErrorKind::Data);
        assert_eq!(Error::solver("ggx", "x").kind(), ErrorKind::Solver);
        assert_eq!(Error::encode("a.png", "PNG", "x").kind(), ErrorKind::Encode);
        let lim = Error::check_limit("a.png: pixels", 5, 4, "max_pixels").unwrap_err();
        assert_eq!(lim.kind(), ErrorKind::Limit);
        assert_eq!(
            lim.to_string(),
            "a.png: pixels: 5 is over the limit of 4 (raise it with max_pixels)"
        );
        assert!(Error::check_limit("n", 4, 4, "p").is_ok());
    }
}
