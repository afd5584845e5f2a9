// The conformance runner: quatspec-verify's --cmd protocol (docs/verify.md, "The
// stdin/stdout protocol") over every function of the crate.  One JSON request per line on
// stdin, one JSON answer per line on stdout, flushed after each, so that it serves one op
// or a whole run alike:
//   {"op":"log","case":"...","inputs":{"q":[1.0,0.0,0.0,0.0]},"jacobians":true}
//   -> {"outputs":{"out":[...]},"jacobians":{"d_q":[...]}}
// Numbers are read with Rust's correctly rounded parser and written in the shortest form
// that reads back as the same double ("nan", "inf", "-inf" as strings, as the vectors).
// No dependency: the few JSON forms a request has are parsed here.

#![forbid(unsafe_code)]

mod dispatch;

mod flat {
    /// A result as its flat values (a scalar is one).
    pub trait Flat {
        fn flat(&self) -> Vec<f64>;
    }

    impl Flat for f64 {
        fn flat(&self) -> Vec<f64> {
            vec![*self]
        }
    }

    impl<const N: usize> Flat for [f64; N] {
        fn flat(&self) -> Vec<f64> {
            self.to_vec()
        }
    }
}

use std::io::{self, BufRead, Write};

#[derive(Debug)]
enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(fields) => fields.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    at: usize,
}

impl Parser<'_> {
    fn error<T>(&self, what: &str) -> Result<T, String> {
        Err(format!("malformed request at byte {}: {}", self.at, what))
    }

    fn space(&mut self) {
        while self.at < self.s.len() && matches!(self.s[self.at], b' ' | b'\t' | b'\r' | b'\n') {
            self.at += 1;
        }
    }

    fn eat(&mut self, c: u8) -> Result<(), String> {
        self.space();
        if self.s.get(self.at) == Some(&c) {
            self.at += 1;
            Ok(())
        } else {
            self.error(&format!("expected '{}'", c as char))
        }
    }

    fn value(&mut self) -> Result<Json, String> {
        self.space();
        match self.s.get(self.at) {
            Some(b'{') => {
                self.at += 1;
                let mut fields = Vec::new();
                self.space();
                if self.s.get(self.at) == Some(&b'}') {
                    self.at += 1;
                    return Ok(Json::Obj(fields));
                }
                loop {
                    self.space();
                    let key = self.string()?;
                    self.eat(b':')?;
                    fields.push((key, self.value()?));
                    self.space();
                    match self.s.get(self.at) {
                        Some(b',') => self.at += 1,
                        Some(b'}') => {
                            self.at += 1;
                            return Ok(Json::Obj(fields));
                        }
                        _ => return self.error("expected ',' or '}'"),
                    }
                }
            }
            Some(b'[') => {
                self.at += 1;
                let mut items = Vec::new();
                self.space();
                if self.s.get(self.at) == Some(&b']') {
                    self.at += 1;
                    return Ok(Json::Arr(items));
                }
                loop {
                    items.push(self.value()?);
                    self.space();
                    match self.s.get(self.at) {
                        Some(b',') => self.at += 1,
                        Some(b']') => {
                            self.at += 1;
                            return Ok(Json::Arr(items));
                        }
                        _ => return self.error("expected ',' or ']'"),
                    }
                }
            }
            Some(b'"') => Ok(Json::Str(self.string()?)),
            Some(b't') => self.word("true", Json::Bool(true)),
            Some(b'f') => self.word("false", Json::Bool(false)),
            Some(b'n') => self.word("null", Json::Null),
            Some(_) => {
                let start = self.at;
                while self.at < self.s.len() && matches!(self.s[self.at], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E') {
                    self.at += 1;
                }
                let text = std::str::from_utf8(&self.s[start..self.at]).unwrap_or("");
                match text.parse::<f64>() {
                    Ok(x) if !text.is_empty() => Ok(Json::Num(x)),
                    _ => self.error("expected a value"),
                }
            }
            None => self.error("unexpected end"),
        }
    }

    fn word(&mut self, w: &str, v: Json) -> Result<Json, String> {
        if self.s[self.at..].starts_with(w.as_bytes()) {
            self.at += w.len();
            Ok(v)
        } else {
            self.error("expected a value")
        }
    }

    fn string(&mut self) -> Result<String, String> {
        if self.s.get(self.at) != Some(&b'"') {
            return self.error("expected a string");
        }
        self.at += 1;
        let mut out = Vec::new();
        while let Some(&c) = self.s.get(self.at) {
            self.at += 1;
            match c {
                b'"' => return String::from_utf8(out).or_else(|_| self.error("a string is not UTF-8")),
                b'\\' => {
                    let e = self.s.get(self.at).copied();
                    self.at += 1;
                    match e {
                        Some(b'"') => out.push(b'"'),
                        Some(b'\\') => out.push(b'\\'),
                        Some(b'/') => out.push(b'/'),
                        Some(b'b') => out.push(8),
                        Some(b'f') => out.push(12),
                        Some(b'n') => out.push(b'\n'),
                        Some(b'r') => out.push(b'\r'),
                        Some(b't') => out.push(b'\t'),
                        Some(b'u') => {
                            // (case ids are ASCII; any other character is kept as '?')
                            self.at += 4;
                            out.push(b'?');
                        }
                        _ => return self.error("a bad escape"),
                    }
                }
                _ => out.push(c),
            }
        }
        self.error("an unterminated string")
    }
}

fn parse(line: &str) -> Result<Json, String> {
    let mut p = Parser { s: line.as_bytes(), at: 0 };
    let v = p.value()?;
    p.space();
    if p.at != p.s.len() {
        return p.error("trailing characters");
    }
    Ok(v)
}

fn number(v: &Json) -> Result<f64, String> {
    match v {
        Json::Num(x) => Ok(*x),
        Json::Str(s) if s == "nan" => Ok(f64::NAN),
        Json::Str(s) if s == "inf" => Ok(f64::INFINITY),
        Json::Str(s) if s == "-inf" => Ok(f64::NEG_INFINITY),
        _ => Err(format!("not a number: {:?}", v)),
    }
}

/// The shortest text that reads back as x (Rust's `{:?}` of a finite double is that, in
/// a form JSON accepts: 1e-300, 0.5, -0.0), non-finite values as the vectors' strings.
fn write_number(out: &mut String, x: f64) {
    if x.is_nan() {
        out.push_str("\"nan\"");
    } else if x.is_infinite() {
        out.push_str(if x > 0.0 { "\"inf\"" } else { "\"-inf\"" });
    } else {
        out.push_str(&format!("{:?}", x));
    }
}

fn write_block(out: &mut String, names: &[(&str, usize)], values: &[Vec<f64>]) {
    out.push('{');
    for (k, ((name, _), vals)) in names.iter().zip(values).enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push_str(&format!("\"{}\":[", name));
        for (j, x) in vals.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            write_number(out, *x);
        }
        out.push(']');
    }
    out.push('}');
}

fn quoted(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The answer line of one request.
fn answer(line: &str) -> String {
    let req = match parse(line) {
        Ok(r) => r,
        Err(e) => return format!("{{\"error\":\"{}\"}}", quoted(&e)),
    };
    let op = match req.get("op") {
        Some(Json::Str(s)) => s.clone(),
        _ => return "{\"error\":\"a request without an op\"}".to_string(),
    };
    let entry = match dispatch::ENTRIES.iter().find(|e| e.name == op) {
        Some(e) => e,
        None => return "{\"not_provided\":true}".to_string(),
    };
    let mut inputs = Vec::new();
    for (name, size) in entry.inputs {
        let v = match req.get("inputs").and_then(|i| i.get(name)) {
            Some(v) => v,
            None => return format!("{{\"error\":\"input {} missing\"}}", name),
        };
        let vals: Result<Vec<f64>, String> = match v {
            Json::Arr(items) => items.iter().map(number).collect(),
            other => number(other).map(|x| vec![x]),
        };
        match vals {
            Ok(vals) if vals.len() == *size => inputs.push(vals),
            Ok(vals) => return format!("{{\"error\":\"input {} has {} values, expected {}\"}}", name, vals.len(), size),
            Err(e) => return format!("{{\"error\":\"input {}: {}\"}}", name, quoted(&e)),
        }
    }
    let jacobians = !matches!(req.get("jacobians"), Some(Json::Bool(false)));
    let mut out = String::from("{\"outputs\":");
    if jacobians {
        let r = (entry.with_jacobians)(&inputs);
        let n = entry.outputs.len();
        write_block(&mut out, entry.outputs, &r[..n]);
        out.push_str(",\"jacobians\":");
        write_block(&mut out, entry.jacobians, &r[n..]);
    } else {
        write_block(&mut out, entry.outputs, &(entry.value)(&inputs));
    }
    out.push('}');
    out
}

fn main() {
    let stdin = io::stdin();
    let stdout = io::stdout();
    let mut out = stdout.lock();
    for line in stdin.lock().lines() {
        let line = match line {
            Ok(l) => l,
            Err(e) => {
                eprintln!("{}: cannot read stdin: {}", env!("CARGO_BIN_NAME"), e);
                std::process::exit(2);
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        // one flushed line per request: verify pins a crash to the case not answered
        if writeln!(out, "{}", answer(&line)).and_then(|_| out.flush()).is_err() {
            std::process::exit(2);
        }
    }
}
