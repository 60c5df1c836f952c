//! [`LiveConfig`] and [`LiveRate`]: where the live view listens and how fast a watched run goes;
//! [`LiveAddress`], the `HOST:PORT` of `train --live`.

use std::fmt;
use std::net::IpAddr;
use std::str::FromStr;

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

impl FromStr for LiveRate {
    type Err = RecordError;

    /// `realtime`, `max` or a number of steps per second (validated as [`LiveConfig::validate`]
    /// does).
    fn from_str(text: &str) -> Result<Self> {
        let rate = match text.trim() {
            "realtime" => Self::Realtime,
            "max" => Self::Max,
            number => Self::StepsPerSecond(number.parse().map_err(|_| RecordError::InvalidConfig {
                field: "LiveConfig::rate",
                value: format!("{text:?}"),
                reason: RATE_REASON,
            })?),
        };
        LiveConfig { rate, ..LiveConfig::default() }.validate()?;
        Ok(rate)
    }
}

/// What a rate must be.
const RATE_REASON: &str = "must be \"realtime\", \"max\" or a number of steps per second in (0, 1e9]";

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
            return bad("LiveConfig::address", format!("{:?}", self.address), ADDRESS_REASON);
        }
        if let LiveRate::StepsPerSecond(rate) = self.rate
            && !(rate.is_finite() && rate > 0.0 && rate <= 1e9)
        {
            return bad("LiveConfig::rate", rate.to_string(), RATE_REASON);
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

/// Where `train --live HOST:PORT` listens: `HOST:PORT`, `[IPv6]:PORT`, a bare `HOST` or a bare
/// `PORT`; what is left out stays as configured.
///
/// # Example
/// ```
/// use sonarq_record::live::LiveAddress;
/// let a: LiveAddress = "0.0.0.0:9000".parse()?;
/// assert_eq!((a.host.as_deref(), a.port), (Some("0.0.0.0"), Some(9000)));
/// let v6: LiveAddress = "[::1]:0".parse()?;
/// assert_eq!((v6.host.as_deref(), v6.port), (Some("::1"), Some(0)));
/// assert_eq!("9001".parse::<LiveAddress>()?.host, None);
/// assert!("localhost:99999".parse::<LiveAddress>().is_err());
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LiveAddress {
    /// `live.address`, if given.
    pub host: Option<String>,
    /// `live.port`, if given.
    pub port: Option<u16>,
}

impl FromStr for LiveAddress {
    type Err = RecordError;

    fn from_str(text: &str) -> Result<Self> {
        let bad = |field, reason| RecordError::InvalidConfig { field, value: format!("{text:?}"), reason };
        let port_of =
            |p: &str| p.parse::<u16>().map_err(|_| bad("LiveConfig::port", "must be a port in 0..=65535"));
        let (host, port) = if let Some(rest) = text.strip_prefix('[') {
            // `[IPv6]:PORT` or `[IPv6]`.
            let Some((host, tail)) = rest.split_once(']') else {
                return Err(bad("LiveConfig::address", "an IPv6 address in brackets needs its `]`"));
            };
            let port = match tail {
                "" => None,
                _ => Some(port_of(tail.strip_prefix(':').unwrap_or(tail))?),
            };
            (Some(host), port)
        } else if text.bytes().all(|b| b.is_ascii_digit()) {
            (None, Some(port_of(text)?))
        } else if text.matches(':').count() == 1 {
            let (host, port) = text.split_once(':').unwrap_or((text, ""));
            (Some(host), Some(port_of(port)?))
        } else {
            // A host name, an IPv4 address, or an IPv6 address without a port.
            (Some(text), None)
        };
        if let Some(host) = host
            && !is_host(host)
        {
            return Err(bad("LiveConfig::address", ADDRESS_REASON));
        }
        Ok(Self { host: host.map(str::to_owned), port })
    }
}

/// What an address must be.
const ADDRESS_REASON: &str = "must be an IP address or a host name (e.g. 127.0.0.1, 0.0.0.0, localhost)";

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
    fn rates_parse_from_flag_text_and_are_validated() {
        assert_eq!("realtime".parse::<LiveRate>().unwrap(), LiveRate::Realtime);
        assert_eq!("max".parse::<LiveRate>().unwrap(), LiveRate::Max);
        assert_eq!("25".parse::<LiveRate>().unwrap(), LiveRate::StepsPerSecond(25.0));
        for text in ["fast", "0", "-3", "nan", ""] {
            let err = text.parse::<LiveRate>().unwrap_err().to_string();
            assert!(err.contains("LiveConfig::rate"), "{text:?}: {err}");
        }
    }

    #[test]
    fn addresses_parse_host_and_port_each_optional() {
        let parse = |t: &str| t.parse::<LiveAddress>().map(|a| (a.host, a.port));
        assert_eq!(parse("127.0.0.1:9000").unwrap(), (Some("127.0.0.1".into()), Some(9000)));
        assert_eq!(parse("localhost").unwrap(), (Some("localhost".into()), None));
        assert_eq!(parse("0").unwrap(), (None, Some(0)));
        assert_eq!(parse("::1").unwrap(), (Some("::1".into()), None));
        assert_eq!(parse("[::1]").unwrap(), (Some("::1".into()), None));
        assert_eq!(parse("[::1]:8000").unwrap(), (Some("::1".into()), Some(8000)));
        for (text, field) in [
            ("host:70000", "LiveConfig::port"),
            ("host:", "LiveConfig::port"),
            ("99999", "LiveConfig::port"),
            ("bad host:80", "LiveConfig::address"),
            ("[::1", "LiveConfig::address"),
            (":80", "LiveConfig::address"),
        ] {
            let Err(RecordError::InvalidConfig { field: f, value, .. }) = text.parse::<LiveAddress>() else {
                panic!("{text:?} passed")
            };
            assert_eq!((f, value), (field, format!("{text:?}")));
        }
    }

    #[test]
    fn ipv6_addresses_are_bracketed_with_their_port() {
        let v6 = LiveConfig { address: "::1".into(), ..LiveConfig::default() };
        assert_eq!(v6.host_port(9000), "[::1]:9000");
        assert_eq!(LiveConfig::default().host_port(8765), "127.0.0.1:8765");
    }
}
