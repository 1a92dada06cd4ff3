//! The one place where a device name (`cpu`, `cuda:N`) becomes a candle device.

use candle_core::Device;

use crate::ModelError;

/// `cpu`, or `cuda:N` (`cuda` = `cuda:0`) in builds with the `cuda` feature.
pub fn device(name: &str) -> Result<Device, ModelError> {
    match name {
        "cpu" => Ok(Device::Cpu),
        other if other == "cuda" || other.starts_with("cuda:") => {
            let ordinal: usize = match other.strip_prefix("cuda:") {
                None => 0,
                Some(n) => n.parse().map_err(|_| ModelError::Device(other.into(), "bad ordinal".into()))?,
            };
            if !cfg!(feature = "cuda") {
                return Err(ModelError::Device(other.into(), "built without the `cuda` feature".into()));
            }
            Device::new_cuda(ordinal).map_err(|e| ModelError::Device(other.into(), e.to_string()))
        }
        other => Err(ModelError::Device(other.into(), "expected `cpu` or `cuda:N`".into())),
    }
}
