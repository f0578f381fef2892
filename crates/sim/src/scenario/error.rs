//! [`ScenarioError`]: what is wrong with a scenario, and where.

use std::fmt;

/// A scenario that could not be read, parsed or accepted.
///
/// Displays as ``<file>:<line>:<col>: field `<path>`: <what> (got <value>, expected <..>)``;
/// line and column are 1-based (column in characters). The location is omitted when unknown
/// (line 0), e.g. for a file that cannot be opened.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file (or origin) the text came from.
    pub origin: Box<str>,
    /// 1-based line of the offending key or value; 0 when not known.
    pub line: u32,
    /// 1-based column, in characters; 0 when not known.
    pub column: u32,
    /// Dotted path of the field (`sim.dt_s`, `pilot[3].t_s`); empty for the document as a whole.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// The offending value, as written or as read, if there is one.
    pub got: Option<String>,
    /// What was expected, if it can be said.
    pub expected: Option<Box<str>>,
    /// Another field of the same check, named instead of `field` when the file does not write
    /// `field` but writes this one (a mass too large for the default `omega_max` is the mass's
    /// error: the user wrote the mass).
    pub alternative: Option<Box<Alternative>>,
}

/// The other field of a check that involves two (see [`ScenarioError::alternative`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Alternative {
    /// Dotted path of the field.
    pub field: String,
    /// Its value.
    pub got: String,
    /// What it should have been, given the other field's value.
    pub expected: String,
}

impl ScenarioError {
    pub(crate) fn document(origin: &str, message: impl Into<String>) -> Self {
        Self {
            origin: origin.into(),
            line: 0,
            column: 0,
            field: String::new(),
            message: message.into(),
            got: None,
            expected: None,
            alternative: None,
        }
    }

    /// A semantic error of `field`, located later against the document.
    pub(crate) fn value(
        field: impl Into<String>,
        message: impl Into<String>,
        got: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self {
            origin: "".into(),
            line: 0,
            column: 0,
            field: field.into(),
            message: message.into(),
            got: Some(short_value(&got.to_string())),
            expected: Some(expected.into().into_boxed_str()),
            alternative: None,
        }
    }
}

/// `got` as shown in a message: a long number in exponent form (`1e300`, not 301 digits), and
/// anything else cut to 80 characters (a hostile file can make a value arbitrarily long).
fn short_value(got: &str) -> String {
    match got.parse::<f64>() {
        Ok(v) if got.len() > 24 => format!("{v:e}"),
        _ => clip(got, 80),
    }
}

/// Shows a string with its control characters escaped (`\u{1b}`), so that a message quoting a
/// hostile file cannot drive the terminal it is printed on.
struct Printable<'a>(&'a str);

impl fmt::Display for Printable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            if c.is_control() {
                write!(f, "{}", c.escape_default())?;
            } else {
                write!(f, "{c}")?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Printable(&self.origin))?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        write!(f, ": ")?;
        if !self.field.is_empty() {
            write!(f, "field `{}`: ", Printable(&self.field))?;
        }
        write!(f, "{}", Printable(&self.message))?;
        match (&self.got, &self.expected) {
            (Some(g), Some(e)) => write!(f, " (got {}, expected {})", Printable(g), Printable(e)),
            (Some(g), None) => write!(f, " (got {})", Printable(g)),
            (None, Some(e)) => write!(f, " (expected {})", Printable(e)),
            (None, None) => Ok(()),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// `s` cut to at most `n` characters, with `…` when cut (a hostile file can make the parser's
/// message or the key path arbitrarily long).
pub(crate) fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// Checks that an array of `len` entries has at most `max`; the error names the first entry
/// beyond the limit, `<array>[<max>]` (`what` says what the entries are, plural).
pub(crate) fn at_most(
    array: &str,
    what: &str,
    len: usize,
    max: usize,
) -> Result<(), ScenarioError> {
    if len <= max {
        return Ok(());
    }
    Err(ScenarioError::value(
        format!("{array}[{max}]"),
        format!("too many {what}"),
        len,
        format!("at most {max}"),
    ))
}
