//! The network's named tensors: trainable variables and batch-norm buffers, kept in a `BTreeMap` so
//! every walk over them (initialisation, saving, the optimiser) is in sorted-name order. `Vb` is
//! the builder handed to each layer's `new(cfg, vb)`, in the manner of candle's `VarBuilder`.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use candle_core::{DType, Device, Shape, Tensor, Var};

use crate::init::Init;
use crate::ModelError;

pub struct Entry {
    pub var: Var,
    pub init: Init,
    /// Optimised by Adam (false for batch-norm running statistics).
    pub trainable: bool,
}

pub struct ParamStore {
    entries: Mutex<BTreeMap<String, Entry>>,
    /// When loading: the saved tensors, consumed as the layers ask for them.
    source: Mutex<Option<HashMap<String, Tensor>>>,
    pub device: Device,
    pub dtype: DType,
}

impl ParamStore {
    /// A store whose tensors start at zero, to be filled by `initialise`.
    pub fn new(dtype: DType, device: &Device) -> Arc<ParamStore> {
        Arc::new(ParamStore { entries: Mutex::default(), source: Mutex::new(None), device: device.clone(), dtype })
    }

    /// A store whose tensors come from `tensors` (e.g. a safetensors file).
    pub fn from_tensors(tensors: HashMap<String, Tensor>, dtype: DType, device: &Device) -> Arc<ParamStore> {
        Arc::new(ParamStore { entries: Mutex::default(), source: Mutex::new(Some(tensors)), device: device.clone(), dtype })
    }

    pub fn root(self: &Arc<Self>) -> Vb {
        Vb { store: self.clone(), prefix: String::new() }
    }

    fn get(&self, name: String, shape: Shape, init: Init, trainable: bool) -> Result<Var, ModelError> {
        let mut entries = self.entries.lock().expect("store lock");
        if entries.contains_key(&name) {
            return Err(ModelError::Input(format!("tensor `{name}` is created twice")));
        }
        let value = match self.source.lock().expect("store lock").as_mut() {
            Some(src) => {
                let t = src.remove(&name).ok_or_else(|| ModelError::Input(format!("saved weights lack `{name}`")))?;
                if t.shape() != &shape {
                    return Err(ModelError::Input(format!(
                        "saved `{name}` has shape {:?}, the architecture wants {:?}",
                        t.dims(),
                        shape.dims()
                    )));
                }
                t.to_dtype(self.dtype)?.to_device(&self.device)?
            }
            None => Tensor::zeros(shape, self.dtype, &self.device)?,
        };
        let var = Var::from_tensor(&value)?;
        entries.insert(name, Entry { var: var.clone(), init, trainable });
        Ok(var)
    }

    /// Checks that loading used every saved tensor (a leftover means a different architecture).
    pub fn finish_loading(&self) -> Result<(), ModelError> {
        if let Some(src) = self.source.lock().expect("store lock").take() {
            let mut left: Vec<_> = src.keys().cloned().collect();
            left.sort();
            if !left.is_empty() {
                return Err(ModelError::Input(format!("saved weights have tensors the architecture lacks: {left:?}")));
            }
        }
        Ok(())
    }

    /// Draws every tensor from its own seeded stream, `k` being its index in sorted-name order.
    pub fn initialise(&self, seed: u64) -> Result<(), ModelError> {
        let entries = self.entries.lock().expect("store lock");
        for (k, e) in entries.values().enumerate() {
            let mut rng = stage_api::rng::stream(seed, "init", k as u64);
            let t = e.init.sample(e.var.shape(), &mut rng, &self.device)?.to_dtype(self.dtype)?;
            e.var.set(&t)?;
        }
        Ok(())
    }

    /// (name, var) of the trainable tensors, sorted by name.
    pub fn trainable(&self) -> Vec<(String, Var)> {
        let entries = self.entries.lock().expect("store lock");
        entries.iter().filter(|(_, e)| e.trainable).map(|(n, e)| (n.clone(), e.var.clone())).collect()
    }

    /// Every tensor (variables and buffers) by name, for saving.
    pub fn tensors(&self) -> BTreeMap<String, Tensor> {
        let entries = self.entries.lock().expect("store lock");
        entries.iter().map(|(n, e)| (n.clone(), e.var.as_tensor().clone())).collect()
    }

    /// Overwrites every tensor present in `values` (restoring a checkpoint).
    pub fn restore(&self, values: &HashMap<String, Tensor>) -> Result<(), ModelError> {
        let entries = self.entries.lock().expect("store lock");
        for (name, e) in entries.iter() {
            let t = values.get(name).ok_or_else(|| ModelError::Input(format!("checkpoint lacks `{name}`")))?;
            e.var.set(&t.to_dtype(self.dtype)?.to_device(&self.device)?)?;
        }
        Ok(())
    }

    pub fn parameter_count(&self) -> usize {
        let entries = self.entries.lock().expect("store lock");
        entries.values().filter(|e| e.trainable).map(|e| e.var.elem_count()).sum()
    }
}

/// A prefix inside a store, handed to layer constructors.
#[derive(Clone)]
pub struct Vb {
    store: Arc<ParamStore>,
    prefix: String,
}

impl Vb {
    /// The builder for a sub-layer named `name`.
    pub fn pp(&self, name: impl std::fmt::Display) -> Vb {
        let prefix = if self.prefix.is_empty() { name.to_string() } else { format!("{}.{name}", self.prefix) };
        Vb { store: self.store.clone(), prefix }
    }
    fn path(&self, name: &str) -> String {
        if self.prefix.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.prefix)
        }
    }
    /// A trainable tensor.
    pub fn var(&self, name: &str, shape: impl Into<Shape>, init: Init) -> Result<Tensor, ModelError> {
        Ok(self.store.get(self.path(name), shape.into(), init, true)?.as_tensor().clone())
    }
    /// A non-trainable tensor updated in place by its layer (batch-norm running statistics).
    pub fn buffer(&self, name: &str, shape: impl Into<Shape>, init: Init) -> Result<Var, ModelError> {
        self.store.get(self.path(name), shape.into(), init, false)
    }
    pub fn device(&self) -> &Device {
        &self.store.device
    }
    pub fn dtype(&self) -> DType {
        self.store.dtype
    }
}
