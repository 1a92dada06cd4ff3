//! Recurrent cells (TensorFlow layouts: one kernel over [input, h]) and their stack. Training runs
//! layer by layer over the whole window, so each layer's input projection for all steps is one
//! matmul and a step costs one matmul with the recurrent half of the kernel.

pub mod gru;
pub mod lstm;
pub mod rnn;

use candle_core::Tensor;

use crate::param_store::Vb;
use crate::params::Variant;
use crate::ModelError;

/// A cell's state between steps.
#[derive(Clone)]
pub enum CellState {
    H(Tensor),
    Lstm { h: Tensor, c: Tensor },
}

impl CellState {
    pub fn h(&self) -> &Tensor {
        match self {
            CellState::H(h) | CellState::Lstm { h, .. } => h,
        }
    }
}

pub enum Cell {
    Rnn(rnn::RnnCell),
    Gru(gru::GruCell),
    Lstm(lstm::LstmCell),
}

impl Cell {
    pub fn new(variant: Variant, input: usize, hidden: usize, vb: Vb) -> Result<Self, ModelError> {
        Ok(match variant {
            Variant::Rnn => Cell::Rnn(rnn::RnnCell::new(input, hidden, vb)?),
            Variant::Gru => Cell::Gru(gru::GruCell::new(input, hidden, vb)?),
            Variant::Lstm => Cell::Lstm(lstm::LstmCell::new(input, hidden, vb)?),
            other => return Err(ModelError::Input(format!("`{}` is not a recurrent cell", other.name()))),
        })
    }

    /// Input projection of every row: (N, in) → (N, G), bias included.
    pub fn project(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        match self {
            Cell::Rnn(c) => c.project(x),
            Cell::Gru(c) => c.project(x),
            Cell::Lstm(c) => c.project(x),
        }
    }

    /// One step from this step's input projection (B, G).
    pub fn step(&self, xp: &Tensor, state: &CellState) -> Result<CellState, ModelError> {
        match self {
            Cell::Rnn(c) => c.step(xp, state),
            Cell::Gru(c) => c.step(xp, state),
            Cell::Lstm(c) => c.step(xp, state),
        }
    }

    pub fn zero_state(&self, batch: usize, like: &Tensor) -> Result<CellState, ModelError> {
        let h = |n: usize| Tensor::zeros((batch, n), like.dtype(), like.device());
        Ok(match self {
            Cell::Rnn(c) => CellState::H(h(c.hidden)?),
            Cell::Gru(c) => CellState::H(h(c.hidden)?),
            Cell::Lstm(c) => CellState::Lstm { h: h(c.hidden)?, c: h(c.hidden)? },
        })
    }
}

/// Stacked cells, each feeding its h to the next; the top h is the module's output.
pub struct Recurrent {
    pub cells: Vec<Cell>,
}

impl Recurrent {
    pub fn new(variant: Variant, layers: usize, input: usize, hidden: usize, vb: Vb) -> Result<Self, ModelError> {
        let cells = (0..layers)
            .map(|l| Cell::new(variant, if l == 0 { input } else { hidden }, hidden, vb.pp(format!("cell{l}"))))
            .collect::<Result<_, _>>()?;
        Ok(Recurrent { cells })
    }

    /// A whole sequence from zero states: (T, B, in) → top h (T, B, H).
    pub fn forward_seq(&self, x: &Tensor) -> Result<Tensor, ModelError> {
        let (t, b, _) = x.dims3()?;
        let mut inp = x.clone();
        for cell in &self.cells {
            let xp = cell.project(&inp.reshape((t * b, inp.dim(2)?))?)?;
            let xp = xp.reshape((t, b, xp.dim(1)?))?;
            if let Cell::Lstm(lstm) = cell {
                if let Some(hs) = lstm.forward_seq(&xp)? {
                    inp = hs;
                    continue;
                }
            }
            let mut st = cell.zero_state(b, x)?;
            let mut hs = Vec::with_capacity(t);
            for k in 0..t {
                st = cell.step(&xp.get(k)?, &st)?;
                hs.push(st.h().clone());
            }
            inp = Tensor::stack(&hs, 0)?;
        }
        Ok(inp)
    }

    /// Zero states of every layer.
    pub fn zero_states(&self, batch: usize, like: &Tensor) -> Result<Vec<CellState>, ModelError> {
        self.cells.iter().map(|c| c.zero_state(batch, like)).collect()
    }

    /// One step of the stack: (B, in) → top h (B, H), updating `states`.
    pub fn step(&self, x: &Tensor, states: &mut [CellState]) -> Result<Tensor, ModelError> {
        let mut inp = x.clone();
        for (cell, st) in self.cells.iter().zip(states.iter_mut()) {
            *st = cell.step(&cell.project(&inp)?, st)?;
            inp = st.h().clone();
        }
        Ok(inp)
    }
}
