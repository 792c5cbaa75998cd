//! `meshseq_key_frame_options`: how a key frame given as handles is edited
//! (static ARAP or SR-ARAP).

use crate::boundary::call;
use crate::error::{Error, Result};
use crate::raw;
use crate::status::meshseq_status;
use meshseq::{DEFAULT_SR_ALPHA, KeyFrameMethod};

/// Static ARAP (Sorkine–Alexa 2007), the default.
pub const MESHSEQ_KEY_FRAME_ARAP: u32 = 0;
/// SR-ARAP (Levi–Gotsman 2015): ARAP plus a rotation-smoothness term of weight `sr_alpha`.
pub const MESHSEQ_KEY_FRAME_SR_ARAP: u32 = 1;

/// How a handle key frame is edited. Initialise with meshseq_key_frame_options_default().
/// Calls taking it read it during the call only (the caller keeps ownership).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_key_frame_options {
    /// `sizeof(meshseq_key_frame_options)`, set by meshseq_key_frame_options_default().
    pub struct_size: usize,
    /// MESHSEQ_KEY_FRAME_ARAP (default) or MESHSEQ_KEY_FRAME_SR_ARAP; any other value is
    /// MESHSEQ_ERR_INVALID_ARGUMENT.
    pub method: u32,
    /// SR-ARAP only (ignored and not checked for ARAP): dimensionless weight of the
    /// rotation-smoothness term, relative to the frame's surface area; finite and >= 0
    /// (default 0.02, as CGAL's SRE_ARAP; 0 gives ARAP).
    pub sr_alpha: f64,
}

crate::versioned::versioned!(meshseq_key_frame_options {
    struct_size,
    method,
    sr_alpha
});

impl Default for meshseq_key_frame_options {
    fn default() -> Self {
        meshseq_key_frame_options {
            struct_size: std::mem::size_of::<Self>(),
            method: MESHSEQ_KEY_FRAME_ARAP,
            sr_alpha: DEFAULT_SR_ALPHA,
        }
    }
}

impl meshseq_key_frame_options {
    /// The method of the caller's struct at `ptr` (argument `name`; NULL: ARAP).
    pub(crate) fn read(ptr: *const Self, name: &str) -> Result<KeyFrameMethod> {
        let o = raw::options(ptr, Self::default(), name)?;
        let method = match o.method {
            MESHSEQ_KEY_FRAME_ARAP => KeyFrameMethod::Arap,
            MESHSEQ_KEY_FRAME_SR_ARAP => KeyFrameMethod::SrArap { alpha: o.sr_alpha },
            other => {
                return Err(Error::invalid_argument(format!(
                    "`{name}`.method is {other}, not one of MESHSEQ_KEY_FRAME_*"
                )));
            }
        };
        method
            .check()
            .map_err(|e| Error::invalid_argument(format!("`{name}`.sr_alpha: {}", e.message())))?;
        Ok(method)
    }
}

/// Fills `opts` with the defaults (MESHSEQ_KEY_FRAME_ARAP, sr_alpha 0.02) and sets
/// `opts->struct_size`.
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_key_frame_options_default(
    opts: *mut meshseq_key_frame_options,
) -> meshseq_status {
    call("meshseq_key_frame_options_default", || {
        raw::write(opts, meshseq_key_frame_options::default(), "opts")
    })
}
