//! The isosurface's expression language: numbers, `x`, `y`, `z`, `pi`, `+ - * / ^`, unary minus,
//! parentheses, `sin cos tan exp log sqrt abs floor` (one argument), `min max` (two) and
//! POV-Ray's `f_sphere(x, y, z, r)` and `f_torus(x, y, z, major, minor)`, parsed by recursive
//! descent and compiled to a flat postfix program ([`Program`]) that the evaluators run on a
//! fixed stack.
//!
//! Precedence as POV-Ray's: `^` binds tightest and to the right, then unary minus (so `-x^2` is
//! `-(x^2)`), then `* /`, then `+ -`, each of those to the left. Every error names its column
//! (characters from 1); no input panics: nesting and stack depth are bounded.

use std::fmt;

/// The most values a program keeps on its stack at once.
pub const MAX_STACK: usize = 64;
/// The deepest nesting of parentheses, calls and unary minus the parser follows.
const MAX_NESTING: usize = 48;
/// The longest expression accepted, in characters.
const MAX_LENGTH: usize = 4096;

/// A one-argument function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unary {
    /// sin.
    Sin,
    /// cos.
    Cos,
    /// tan.
    Tan,
    /// exp.
    Exp,
    /// Natural log.
    Log,
    /// Square root.
    Sqrt,
    /// Absolute value.
    Abs,
    /// Round down.
    Floor,
}

/// One instruction of a compiled expression (postfix: operands are on the stack).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Push a number.
    Const(f64),
    /// Push the point's x, y or z (0, 1, 2).
    Var(u8),
    /// Pop b, a; push a + b.
    Add,
    /// Pop b, a; push a − b.
    Sub,
    /// Pop b, a; push a · b.
    Mul,
    /// Pop b, a; push a / b.
    Div,
    /// Pop b, a; push a^b.
    Pow,
    /// Pop a; push a^n (an integer exponent written as a literal).
    PowI(i32),
    /// Pop a; push −a.
    Neg,
    /// Pop a; push f(a).
    Call(Unary),
    /// Pop b, a; push min(a, b).
    Min,
    /// Pop b, a; push max(a, b).
    Max,
    /// Pop r, z, y, x; push √(x² + y² + z²) − r.
    Sphere,
    /// Pop minor, major, z, y, x; push √((√(x² + z²) − major)² + y²) − minor.
    Torus,
}

/// A compiled expression: its instructions, postfix.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The instructions (only [`compile`] makes them, so every program is well formed: each
    /// instruction finds its operands on the stack, and the stack fits [`MAX_STACK`]).
    pub(super) ops: Vec<Op>,
}

/// What is wrong with an expression, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExprError {
    /// Column (characters from 1) where the problem is.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "column {}: {}", self.column, self.message)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Symbol(char),
    End,
}

/// Splits `text` into tokens with their columns.
fn tokens(text: &str) -> Result<Vec<(Token, usize)>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let (value, next) = number(&chars, i)?;
            out.push((Token::Number(value), column));
            i = next;
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Token::Name(chars[start..i].iter().collect()), column));
        } else if "+-*/^(),".contains(c) {
            out.push((Token::Symbol(c), column));
            i += 1;
        } else {
            return Err(error(column, format!("unexpected character '{c}'")));
        }
    }
    out.push((Token::End, chars.len() + 1));
    Ok(out)
}

/// The number starting at `chars[i]` (digits, a point, an exponent) and the index after it.
fn number(chars: &[char], mut i: usize) -> Result<(f64, usize), ExprError> {
    let start = i;
    let digits = |i: &mut usize| {
        while *i < chars.len() && chars[*i].is_ascii_digit() {
            *i += 1;
        }
    };
    digits(&mut i);
    if i < chars.len() && chars[i] == '.' {
        i += 1;
        digits(&mut i);
    }
    if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
        let mut j = i + 1;
        if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
            j += 1;
        }
        if j < chars.len() && chars[j].is_ascii_digit() {
            i = j;
            digits(&mut i);
        }
    }
    let text: String = chars[start..i].iter().collect();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok((v, i)),
        _ => Err(error(start + 1, format!("'{text}' is not a finite number"))),
    }
}

fn error(column: usize, message: String) -> ExprError {
    ExprError { column, message }
}

/// The functions by name: (name, number of arguments, instruction).
const FUNCTIONS: [(&str, usize, Op); 12] = [
    ("sin", 1, Op::Call(Unary::Sin)),
    ("cos", 1, Op::Call(Unary::Cos)),
    ("tan", 1, Op::Call(Unary::Tan)),
    ("exp", 1, Op::Call(Unary::Exp)),
    ("log", 1, Op::Call(Unary::Log)),
    ("sqrt", 1, Op::Call(Unary::Sqrt)),
    ("abs", 1, Op::Call(Unary::Abs)),
    ("floor", 1, Op::Call(Unary::Floor)),
    ("min", 2, Op::Min),
    ("max", 2, Op::Max),
    ("f_sphere", 4, Op::Sphere),
    ("f_torus", 5, Op::Torus),
];

/// The parser's state: the tokens, where it is, and how deep it is nested.
struct Parser {
    tokens: Vec<(Token, usize)>,
    at: usize,
    nesting: usize,
    ops: Vec<Op>,
    /// The columns of the '(' not closed yet.
    open: Vec<usize>,
}

/// Parses and compiles `text`.
pub fn compile(text: &str) -> Result<Program, ExprError> {
    if text.chars().count() > MAX_LENGTH {
        return Err(error(
            MAX_LENGTH + 1,
            format!("the expression is longer than {MAX_LENGTH} characters"),
        ));
    }
    let mut p = Parser {
        tokens: tokens(text)?,
        at: 0,
        nesting: 0,
        ops: Vec::new(),
        open: Vec::new(),
    };
    if p.peek() == &Token::End {
        return Err(error(1, "the expression is empty".to_string()));
    }
    p.sum()?;
    match p.peek().clone() {
        Token::End => {}
        Token::Symbol(')') => return Err(error(p.column(), "unbalanced ')'".to_string())),
        t => {
            return Err(error(
                p.column(),
                format!("expected an operator, found {}", show(&t)),
            ));
        }
    }
    let program = Program { ops: p.ops };
    if program.stack_depth() > MAX_STACK {
        return Err(error(
            1,
            format!("the expression needs more than {MAX_STACK} stack slots"),
        ));
    }
    Ok(program)
}

fn show(t: &Token) -> String {
    match t {
        Token::Number(v) => format!("the number {v}"),
        Token::Name(n) => format!("'{n}'"),
        Token::Symbol(c) => format!("'{c}'"),
        Token::End => "the end".to_string(),
    }
}

impl Parser {
    fn peek(&self) -> &Token {
        &self.tokens[self.at].0
    }

    fn column(&self) -> usize {
        self.tokens[self.at].1
    }

    fn next(&mut self) -> (Token, usize) {
        let t = self.tokens[self.at].clone();
        if self.at + 1 < self.tokens.len() {
            self.at += 1;
        }
        t
    }

    fn eat(&mut self, c: char) -> bool {
        let found = self.peek() == &Token::Symbol(c);
        if found {
            self.next();
        }
        found
    }

    /// Runs `f` one level deeper, refusing to nest beyond [`MAX_NESTING`].
    fn deeper(
        &mut self,
        f: impl FnOnce(&mut Parser) -> Result<(), ExprError>,
    ) -> Result<(), ExprError> {
        if self.nesting >= MAX_NESTING {
            return Err(error(
                self.column(),
                format!("nested more than {MAX_NESTING} deep"),
            ));
        }
        self.nesting += 1;
        let result = f(self);
        self.nesting -= 1;
        result
    }

    /// sum = product (('+' | '-') product)*
    fn sum(&mut self) -> Result<(), ExprError> {
        self.chain([('+', Op::Add), ('-', Op::Sub)], Parser::product)
    }

    /// product = negation (('*' | '/') negation)*
    fn product(&mut self) -> Result<(), ExprError> {
        self.chain([('*', Op::Mul), ('/', Op::Div)], Parser::negation)
    }

    /// `next` (`ops`' symbols `next`)*, folded from the left.
    fn chain(
        &mut self,
        ops: [(char, Op); 2],
        next: fn(&mut Parser) -> Result<(), ExprError>,
    ) -> Result<(), ExprError> {
        next(self)?;
        while let Some(&(_, op)) = ops.iter().find(|(c, _)| self.peek() == &Token::Symbol(*c)) {
            self.next();
            next(self)?;
            self.ops.push(op);
        }
        Ok(())
    }

    /// negation = '-' negation | '+' negation | power
    fn negation(&mut self) -> Result<(), ExprError> {
        if self.eat('-') {
            self.deeper(Parser::negation)?;
            self.ops.push(Op::Neg);
            return Ok(());
        }
        if self.eat('+') {
            return self.deeper(Parser::negation);
        }
        self.power()
    }

    /// power = atom ('^' negation)?, right-associative; a literal integer exponent compiles
    /// to [`Op::PowI`].
    fn power(&mut self) -> Result<(), ExprError> {
        self.atom()?;
        if !self.eat('^') {
            return Ok(());
        }
        let before = self.ops.len();
        self.deeper(Parser::negation)?;
        let literal = match self.ops[before..] {
            [Op::Const(n)] => Some(n),
            [Op::Const(n), Op::Neg] => Some(-n),
            _ => None,
        };
        match literal {
            Some(n) if n.fract() == 0.0 && n.abs() <= 64.0 => {
                self.ops.truncate(before);
                self.ops.push(Op::PowI(n as i32));
            }
            _ => self.ops.push(Op::Pow),
        }
        Ok(())
    }

    /// atom = number | name | name '(' arguments ')' | '(' sum ')'
    fn atom(&mut self) -> Result<(), ExprError> {
        let (token, column) = self.next();
        match token {
            Token::Number(v) => self.ops.push(Op::Const(v)),
            Token::Name(name) => self.name(&name, column)?,
            Token::Symbol('(') => {
                self.open.push(column);
                self.deeper(Parser::sum)?;
                if !self.eat(')') {
                    return Err(error(
                        column,
                        format!(
                            "unbalanced '(': no ')' closes it (found {})",
                            show(self.peek())
                        ),
                    ));
                }
                self.open.pop();
            }
            Token::End if !self.open.is_empty() => {
                let open = self.open[self.open.len() - 1];
                return Err(error(
                    open,
                    "unbalanced '(': the expression ends before its ')'".to_string(),
                ));
            }
            t => {
                return Err(error(
                    column,
                    format!("expected a value, found {}", show(&t)),
                ));
            }
        }
        Ok(())
    }

    /// A variable, `pi`, or a call of a known function.
    fn name(&mut self, name: &str, column: usize) -> Result<(), ExprError> {
        match name {
            "x" => self.ops.push(Op::Var(0)),
            "y" => self.ops.push(Op::Var(1)),
            "z" => self.ops.push(Op::Var(2)),
            "pi" => self.ops.push(Op::Const(std::f64::consts::PI)),
            _ => {
                let Some(&(_, arity, op)) = FUNCTIONS.iter().find(|f| f.0 == name) else {
                    let known: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
                    return Err(error(
                        column,
                        format!(
                            "unknown name '{name}' (known: x, y, z, pi, {})",
                            known.join(", ")
                        ),
                    ));
                };
                self.call(name, column, arity)?;
                self.ops.push(op);
            }
        }
        Ok(())
    }

    /// The parenthesised arguments of `name`, which takes `arity` of them.
    fn call(&mut self, name: &str, column: usize, arity: usize) -> Result<(), ExprError> {
        if !self.eat('(') {
            return Err(error(column, format!("{name} needs '(' and its arguments")));
        }
        self.open.push(column + name.chars().count());
        let mut count = 0;
        if !self.eat(')') {
            loop {
                self.deeper(Parser::sum)?;
                count += 1;
                if self.eat(')') {
                    break;
                }
                if !self.eat(',') {
                    return Err(error(
                        self.column(),
                        format!(
                            "unbalanced '(' of {name}: expected ',' or ')', found {}",
                            show(self.peek())
                        ),
                    ));
                }
            }
        }
        self.open.pop();
        if count != arity {
            let s = if arity == 1 { "" } else { "s" };
            return Err(error(
                column,
                format!("{name} takes {arity} argument{s}, found {count}"),
            ));
        }
        Ok(())
    }
}

impl Op {
    /// How many values the instruction takes off the stack (it pushes one).
    pub fn pops(&self) -> usize {
        match self {
            Op::Const(_) | Op::Var(_) => 0,
            Op::PowI(_) | Op::Neg | Op::Call(_) => 1,
            Op::Sphere => 4,
            Op::Torus => 5,
            _ => 2,
        }
    }
}

impl Program {
    /// The most values on the stack at once while the program runs.
    pub fn stack_depth(&self) -> usize {
        let (mut depth, mut most) = (0usize, 0usize);
        for op in &self.ops {
            depth = depth.saturating_sub(op.pops()) + 1;
            most = most.max(depth);
        }
        most
    }
}
