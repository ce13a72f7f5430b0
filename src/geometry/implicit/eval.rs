//! The evaluator of a compiled expression: one stack machine over [`Program`]'s instructions,
//! generic over the arithmetic ([`Arith`]), so that the point evaluator (`f64`) and the interval
//! evaluator ([`super::interval::Interval`]) run the same instruction list. The stack is a fixed
//! array of [`MAX_STACK`] values (the compiler refuses deeper programs): no allocation per
//! evaluation.

use super::expr::{MAX_STACK, Op, Program, Unary};

/// The arithmetic an evaluation runs in.
pub trait Arith: Copy {
    /// The constant `c`.
    fn constant(c: f64) -> Self;
    /// a + b.
    fn add(self, b: Self) -> Self;
    /// a − b.
    fn sub(self, b: Self) -> Self;
    /// a · b.
    fn mul(self, b: Self) -> Self;
    /// a / b.
    fn div(self, b: Self) -> Self;
    /// a^b.
    fn pow(self, b: Self) -> Self;
    /// aⁿ.
    fn powi(self, n: i32) -> Self;
    /// −a.
    fn neg(self) -> Self;
    /// f(a).
    fn unary(self, f: Unary) -> Self;
    /// min(a, b).
    fn min(self, b: Self) -> Self;
    /// max(a, b).
    fn max(self, b: Self) -> Self;
}

impl Arith for f64 {
    fn constant(c: f64) -> f64 {
        c
    }
    fn add(self, b: f64) -> f64 {
        self + b
    }
    fn sub(self, b: f64) -> f64 {
        self - b
    }
    fn mul(self, b: f64) -> f64 {
        self * b
    }
    fn div(self, b: f64) -> f64 {
        self / b
    }
    fn pow(self, b: f64) -> f64 {
        self.powf(b)
    }
    fn powi(self, n: i32) -> f64 {
        f64::powi(self, n)
    }
    fn neg(self) -> f64 {
        -self
    }
    fn unary(self, f: Unary) -> f64 {
        match f {
            Unary::Sin => self.sin(),
            Unary::Cos => self.cos(),
            Unary::Tan => self.tan(),
            Unary::Exp => self.exp(),
            Unary::Log => self.ln(),
            Unary::Sqrt => self.sqrt(),
            Unary::Abs => self.abs(),
            Unary::Floor => self.floor(),
        }
    }
    fn min(self, b: f64) -> f64 {
        f64::min(self, b)
    }
    fn max(self, b: f64) -> f64 {
        f64::max(self, b)
    }
}

/// √(x² + y² + z²).
fn length<V: Arith>(x: V, y: V, z: V) -> V {
    x.powi(2).add(y.powi(2)).add(z.powi(2)).unary(Unary::Sqrt)
}

impl Program {
    /// The expression's value at (x, y, z) in the arithmetic `V`.
    pub fn run<V: Arith>(&self, x: V, y: V, z: V) -> V {
        let mut stack = [V::constant(0.0); MAX_STACK];
        let mut n = 0usize;
        for op in &self.ops {
            // The compiler checked the depth and the operands of every instruction.
            let top = match *op {
                Op::Const(c) => V::constant(c),
                Op::Var(k) => [x, y, z][usize::from(k)],
                Op::PowI(k) => stack[n - 1].powi(k),
                Op::Neg => stack[n - 1].neg(),
                Op::Call(f) => stack[n - 1].unary(f),
                Op::Sphere => length(stack[n - 4], stack[n - 3], stack[n - 2]).sub(stack[n - 1]),
                Op::Torus => {
                    let [px, py, pz, big, small] = [
                        stack[n - 5],
                        stack[n - 4],
                        stack[n - 3],
                        stack[n - 2],
                        stack[n - 1],
                    ];
                    let ring = px.powi(2).add(pz.powi(2)).unary(Unary::Sqrt).sub(big);
                    ring.powi(2).add(py.powi(2)).unary(Unary::Sqrt).sub(small)
                }
                binary => binary_op(binary, stack[n - 2], stack[n - 1]),
            };
            n = n - op.pops() + 1;
            stack[n - 1] = top;
        }
        stack[0]
    }

    /// The value at the point `p`.
    pub fn at(&self, p: [f64; 3]) -> f64 {
        self.run(p[0], p[1], p[2])
    }
}

/// a `op` b for the two-operand instructions.
fn binary_op<V: Arith>(op: Op, a: V, b: V) -> V {
    match op {
        Op::Add => a.add(b),
        Op::Sub => a.sub(b),
        Op::Mul => a.mul(b),
        Op::Div => a.div(b),
        Op::Pow => a.pow(b),
        Op::Min => a.min(b),
        _ => a.max(b),
    }
}
