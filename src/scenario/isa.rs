//! The instruction sets the lane kernels are compiled for, and the one `OMNISMC_LANES_ISA`
//! names (the choice by measurement is [`super::calibration`]'s, above the lanes).

use std::string::String;
use std::vec::Vec;

use super::error::ParameterError;
use super::input::Input;

/// The environment variable that names the lanes' instruction set for the whole process
/// (one of [`Isa::NAMES`], or `auto`: measure).
pub const ISA_ENV: &str = "OMNISMC_LANES_ISA";

/// An instruction set the lane kernels are compiled for (each is compiled into every x86-64
/// build; the CPU decides at run time which can run).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// AVX-512 (x86-64-v4): 8 `f64` a register.
    Avx512,
    /// AVX2 with FMA available (x86-64-v3; the kernels use no FMA): 4 `f64` a register.
    Avx2,
    /// The target's baseline (SSE2 on x86-64): every CPU.
    Baseline,
}

impl Isa {
    /// Every instruction set, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Baseline];
    /// Their names, as [`ISA_ENV`] and the Python API spell them.
    pub const NAMES: [&'static str; 3] = ["avx512", "avx2", "baseline"];

    /// Its name (one of [`Isa::NAMES`]).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Baseline => "baseline",
        }
    }

    /// From its name; `v4`, `v3` and `scalar` are read too.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name.trim().to_ascii_lowercase().as_str() {
            "avx512" | "v4" => Isa::Avx512,
            "avx2" | "v3" => Isa::Avx2,
            "baseline" | "scalar" => Isa::Baseline,
            _ => return None,
        })
    }

    /// Whether this CPU runs it.
    pub fn is_available(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Avx512 | Isa::Avx2 => false,
            Isa::Baseline => true,
        }
    }

    /// The instruction sets this CPU runs, widest first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.is_available()).collect()
    }
}

impl core::fmt::Display for Isa {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why an instruction set asked for cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IsaError {
    /// [`ISA_ENV`] holds a name that is not one of [`Isa::NAMES`] or `auto`.
    UnknownEnv(String),
    /// The instruction set named (by [`ISA_ENV`] when `from_env`) does not run on this CPU.
    Unavailable {
        /// The one asked for.
        isa: Isa,
        /// Named by [`ISA_ENV`] (else by the caller).
        from_env: bool,
    },
}

impl core::fmt::Display for IsaError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let available = || {
            let names: Vec<&str> = Isa::available().into_iter().map(Isa::name).collect();
            names.join(", ")
        };
        match self {
            IsaError::UnknownEnv(v) => write!(
                f,
                "invalid {ISA_ENV} = {v:?}: expected one of {:?} or \"auto\"",
                Isa::NAMES
            ),
            IsaError::Unavailable { isa, from_env } => write!(
                f,
                "the lanes' instruction set {:?} (named by {}) does not run on this CPU, which \
                 runs: {}",
                isa.name(),
                if *from_env { ISA_ENV } else { "the caller" },
                available()
            ),
        }
    }
}

impl std::error::Error for IsaError {}

impl From<IsaError> for ParameterError {
    /// At `OMNISMC_LANES_ISA` or `lanes_isa` (the Python keyword), with the names that would do.
    fn from(e: IsaError) -> Self {
        let runs = || {
            let names: Vec<&str> = Isa::available().into_iter().map(Isa::name).collect();
            std::format!("one of {names:?} (what this CPU runs) or \"auto\"")
        };
        match e {
            IsaError::UnknownEnv(v) => ParameterError::new(
                ISA_ENV,
                Input::Str(v),
                std::format!("one of {:?} or \"auto\"", Isa::NAMES),
            ),
            IsaError::Unavailable { isa, from_env } => ParameterError::new(
                if from_env { ISA_ENV } else { "lanes_isa" },
                Input::Str(isa.name().into()),
                runs(),
            ),
        }
    }
}

/// What [`ISA_ENV`] asks for: `None` when unset, empty or `auto`.
pub fn env_isa() -> Result<Option<Isa>, IsaError> {
    let Some(value) = std::env::var_os(ISA_ENV) else {
        return Ok(None);
    };
    let value = value.to_string_lossy();
    if value.trim().is_empty() || value.trim().eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    let isa = Isa::from_name(&value).ok_or_else(|| IsaError::UnknownEnv(value.into_owned()))?;
    if !isa.is_available() {
        return Err(IsaError::Unavailable {
            isa,
            from_env: true,
        });
    }
    Ok(Some(isa))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn names_read_back_and_errors_name_their_source() {
        for isa in Isa::ALL {
            assert_eq!(Isa::from_name(isa.name()), Some(isa));
            assert_eq!(
                Isa::from_name(&std::format!(" {} ", isa.name().to_uppercase())),
                Some(isa)
            );
        }
        assert_eq!(Isa::from_name("v4"), Some(Isa::Avx512));
        assert_eq!(Isa::from_name("sse9"), None);
        let e = IsaError::UnknownEnv("sse9".into());
        assert!(e.to_string().contains(ISA_ENV) && e.to_string().contains("sse9"));
        let p = ParameterError::from(e);
        assert_eq!(p.field, ISA_ENV);
        assert!(p.expected.contains("avx512") && p.expected.contains("auto"));
        assert!(Isa::Baseline.is_available());
    }
}
