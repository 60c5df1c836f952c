//! [`LiveConfig`] and [`LiveRate`]: where the live view listens and how fast a watched run goes.

use std::fmt;
use std::net::IpAddr;

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{RecordError, Result};

/// Default port of the live view: Foxglove's default WebSocket port.
pub const DEFAULT_LIVE_PORT: u16 = 8765;
/// Default address of the live view: this machine only.
pub const DEFAULT_LIVE_ADDRESS: &str = "127.0.0.1";
/// The most steps per second a live view publishes (every topic of a step counts once): what a
/// viewer can draw, and what keeps its queue from overflowing.
pub const MAX_PUBLISH_HZ: f64 = 30.0;

/// How fast a run goes while the live view serves it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LiveRate {
    /// `"realtime"` (default): as many policy steps per wall-clock second as the log's simulated
    /// clock has ([`crate::RecordConfig::actions_per_second`], 10 by default), every step
    /// published; the loop sleeps between steps.
    #[default]
    Realtime,
    /// A number: this many policy steps per wall-clock second (the loop sleeps to keep to it),
    /// publishing every `ceil(rate / 30)`-th step.
    StepsPerSecond(f64),
    /// `"max"`: the loop never sleeps; a step is published when 1/30 s has passed since the last
    /// published one.
    Max,
}

impl LiveRate {
    /// Policy steps per wall-clock second the loop is held to (`None` for [`LiveRate::Max`]);
    /// `actions_per_second` is the log's clock, what real time means.
    pub fn steps_per_second(self, actions_per_second: f64) -> Option<f64> {
        match self {
            Self::Realtime => Some(actions_per_second),
            Self::StepsPerSecond(rate) => Some(rate),
            Self::Max => None,
        }
    }
}

impl fmt::Display for LiveRate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Realtime => f.write_str("realtime"),
            Self::StepsPerSecond(rate) => write!(f, "{rate}"),
            Self::Max => f.write_str("max"),
        }
    }
}

impl Serialize for LiveRate {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::Realtime => serializer.serialize_str("realtime"),
            Self::StepsPerSecond(rate) => serializer.serialize_f64(*rate),
            Self::Max => serializer.serialize_str("max"),
        }
    }
}

impl<'de> Deserialize<'de> for LiveRate {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        deserializer.deserialize_any(RateVisitor)
    }
}

struct RateVisitor;

impl Visitor<'_> for RateVisitor {
    type Value = LiveRate;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("\"realtime\", \"max\" or a number of steps per second")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<LiveRate, E> {
        match v {
            "realtime" => Ok(LiveRate::Realtime),
            "max" => Ok(LiveRate::Max),
            other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<LiveRate, E> {
        Ok(LiveRate::StepsPerSecond(v))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<LiveRate, E> {
        Ok(LiveRate::StepsPerSecond(v as f64))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<LiveRate, E> {
        Ok(LiveRate::StepsPerSecond(v as f64))
    }
}

/// The live view: a Foxglove WebSocket server publishing the log's topics while the run goes on
/// (`[live]` in a run config; `train --live`).
///
/// # Example
/// ```
/// use sonarq_record::live::{LiveConfig, LiveRate};
/// let config: LiveConfig = serde_json::from_str(r#"{"enabled": true, "port": 0, "rate": "max"}"#)?;
/// assert_eq!((config.address.as_str(), config.rate), ("127.0.0.1", LiveRate::Max));
/// config.validate()?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LiveConfig {
    /// Serve the live view (default false).
    pub enabled: bool,
    /// Where to listen: an IP address or a host name (default `127.0.0.1`, this machine only;
    /// `0.0.0.0` listens on every interface).
    pub address: String,
    /// TCP port (default 8765); 0 picks a free one, which the run prints.
    pub port: u16,
    /// How fast the run goes: `"realtime"` (default), a number of steps per second, or `"max"`.
    pub rate: LiveRate,
}

impl Default for LiveConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            address: DEFAULT_LIVE_ADDRESS.to_owned(),
            port: DEFAULT_LIVE_PORT,
            rate: LiveRate::Realtime,
        }
    }
}

impl LiveConfig {
    /// Checks every field; the error names the first bad one and its value.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: String, reason| Err(RecordError::InvalidConfig { field, value, reason });
        if !is_host(&self.address) {
            return bad(
                "LiveConfig::address",
                format!("{:?}", self.address),
                "must be an IP address or a host name (e.g. 127.0.0.1, 0.0.0.0, localhost)",
            );
        }
        if let LiveRate::StepsPerSecond(rate) = self.rate
            && !(rate.is_finite() && rate > 0.0 && rate <= 1e9)
        {
            return bad(
                "LiveConfig::rate",
                rate.to_string(),
                "must be \"realtime\", \"max\" or a number of steps per second in (0, 1e9]",
            );
        }
        Ok(())
    }

    /// The address as the host part of `host:port` (an IPv6 address in brackets).
    pub fn bind_host(&self) -> String {
        match self.address.parse::<IpAddr>() {
            Ok(IpAddr::V6(ip)) => format!("[{ip}]"),
            _ => self.address.clone(),
        }
    }

    /// `host:port` with this config's address (see [`LiveConfig::bind_host`]).
    pub fn host_port(&self, port: u16) -> String {
        format!("{}:{port}", self.bind_host())
    }
}

/// An IP address, or a host name of dot-separated labels of letters, digits and hyphens.
fn is_host(address: &str) -> bool {
    if address.parse::<IpAddr>().is_ok() {
        return true;
    }
    let label_ok = |l: &str| {
        !l.is_empty()
            && l.len() <= 63
            && l.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')
            && !l.starts_with('-')
            && !l.ends_with('-')
    };
    !address.is_empty() && address.len() <= 253 && address.split('.').all(label_ok)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_read_from_words_and_numbers_and_write_back() {
        let read = |text: &str| serde_json::from_str::<LiveRate>(text);
        assert_eq!(read("\"realtime\"").unwrap(), LiveRate::Realtime);
        assert_eq!(read("\"max\"").unwrap(), LiveRate::Max);
        assert_eq!(read("250").unwrap(), LiveRate::StepsPerSecond(250.0));
        assert_eq!(read("2.5").unwrap(), LiveRate::StepsPerSecond(2.5));
        let err = read("\"fast\"").unwrap_err().to_string();
        assert!(err.contains("fast") && err.contains("realtime"), "{err}");
        assert!(read("true").is_err(), "a bool is no rate");
        for rate in [LiveRate::Realtime, LiveRate::Max, LiveRate::StepsPerSecond(40.0)] {
            let text = serde_json::to_string(&rate).unwrap();
            assert_eq!(read(&text).unwrap(), rate, "{text} round-trips");
        }
    }

    #[test]
    fn real_time_is_the_log_clock_and_max_is_unpaced() {
        assert_eq!(LiveRate::Realtime.steps_per_second(10.0), Some(10.0));
        assert_eq!(LiveRate::StepsPerSecond(3.0).steps_per_second(10.0), Some(3.0));
        assert_eq!(LiveRate::Max.steps_per_second(10.0), None);
    }

    #[test]
    fn validation_names_the_field_and_value() {
        LiveConfig::default().validate().expect("the default is valid");
        for address in ["0.0.0.0", "::1", "localhost", "robot-7.lab"] {
            LiveConfig { address: address.into(), ..LiveConfig::default() }.validate().expect(address);
        }
        for address in ["", "local host", "a..b", "-x", "127.0.0.1:80"] {
            let err = LiveConfig { address: address.into(), ..LiveConfig::default() }.validate();
            let Err(RecordError::InvalidConfig { field, .. }) = err else { panic!("{address:?} passed") };
            assert_eq!(field, "LiveConfig::address");
        }
        for rate in [0.0, -1.0, f64::NAN, f64::INFINITY, 2e9] {
            let err = LiveConfig { rate: LiveRate::StepsPerSecond(rate), ..LiveConfig::default() }.validate();
            let Err(RecordError::InvalidConfig { field, value, .. }) = err else { panic!("{rate} passed") };
            assert_eq!((field, value), ("LiveConfig::rate", rate.to_string()));
        }
    }

    #[test]
    fn ipv6_addresses_are_bracketed_with_their_port() {
        let v6 = LiveConfig { address: "::1".into(), ..LiveConfig::default() };
        assert_eq!(v6.host_port(9000), "[::1]:9000");
        assert_eq!(LiveConfig::default().host_port(8765), "127.0.0.1:8765");
    }
}
