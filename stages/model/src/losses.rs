//! The training objectives on a batch: the teacher-forced Gaussian NLL (summed over steps and
//! dimensions, averaged over windows) and, for the no-RNN baseline, the squared error of the rest
//! pose (summed over its 3 dimensions, averaged over simulations), both in normalised units.

use candle_core::Tensor;

use crate::data::batch::{FinalBatch, SeqBatch};
use crate::gaussian::beta_nll_sum;
use crate::layers::Mode;
use crate::network::Network;
use crate::ModelError;

/// `beta` > 0 weights each term by σ^2β (`TrainParams::nll_beta`); 0 is the plain NLL.
pub fn sequence_loss(net: &Network, batch: &SeqBatch, mode: Mode, beta: f64) -> Result<Tensor, ModelError> {
    let shape = net.shape(&batch.clouds, mode)?;
    // Windows cut from the same simulation share its encoder pass.
    let rows = shape.index_select(&batch.owner, 0)?;
    let params = net.sequence(&rows, &batch.vel, mode)?;
    Ok((beta_nll_sum(&params, &batch.delta, beta)? / batch.sim_ids.len() as f64)?)
}

pub fn final_loss(net: &Network, batch: &FinalBatch, mode: Mode) -> Result<Tensor, ModelError> {
    let shape = net.shape(&batch.clouds, mode)?;
    let pred = net.final_pose(&shape, &batch.vel, mode)?;
    Ok(((pred - &batch.target)?.sqr()?.sum_all()? / batch.sim_ids.len() as f64)?)
}

/// A scalar loss tensor's value on the host.
pub fn scalar(t: &Tensor) -> Result<f64, ModelError> {
    Ok(t.to_dtype(candle_core::DType::F64)?.to_scalar::<f64>()?)
}
