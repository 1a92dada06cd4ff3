//! From candle's run-time dtype to a kernel's generic float type: the dispatch every custom op shares.

/// Evaluates `$body` with the type name `$t` standing for f32 or f64, as the [`DType`] `$dtype`
/// says; any other dtype returns an error naming the op `$op`. The kernels are generic over their
/// float type, but a custom op learns it only at run time, from its storage or tensors.
///
/// [`DType`]: candle_core::DType
macro_rules! by_dtype {
    ($op:expr, $dtype:expr, $t:ident => $body:expr) => {
        match $dtype {
            ::candle_core::DType::F32 => {
                type $t = f32;
                $body
            }
            ::candle_core::DType::F64 => {
                type $t = f64;
                $body
            }
            // `into` so that callers returning their own error type (with a `From` for
            // candle's) can dispatch too.
            _ => return Err(::candle_core::Error::Msg(format!("{}: only f32 and f64", $op)).bt().into()),
        }
    };
}

pub(crate) use by_dtype;
