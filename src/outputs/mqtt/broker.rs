//! The broker's address as configured: `mqtt://HOST:PORT` or `mqtts://HOST:PORT`.

use std::fmt;

/// A parsed broker URL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BrokerUrl {
    /// Host name or IP address (an IPv6 address without its brackets).
    pub host: String,
    /// TCP port.
    pub port: u16,
    /// Whether the connection is TLS (`mqtts://`).
    pub tls: bool,
}

impl BrokerUrl {
    /// Parses `mqtt://HOST:PORT` or `mqtts://HOST:PORT` (`[v6]:PORT` for an IPv6 address);
    /// the error says what is wrong.
    pub fn parse(url: &str) -> Result<Self, String> {
        let (tls, rest) = if let Some(rest) = url.strip_prefix("mqtts://") {
            (true, rest)
        } else if let Some(rest) = url.strip_prefix("mqtt://") {
            (false, rest)
        } else {
            return Err(format!("`{url}` does not start with mqtt:// or mqtts://"));
        };
        let (host, port) = rest
            .rsplit_once(':')
            .ok_or_else(|| format!("`{url}` has no port"))?;
        let host = match host.strip_prefix('[') {
            Some(v6) => v6
                .strip_suffix(']')
                .ok_or_else(|| format!("`{url}`: unclosed `[`"))?,
            None => host,
        };
        let valid_host = !host.is_empty()
            && host
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | ':'));
        if !valid_host {
            return Err(format!("`{url}` has no valid host"));
        }
        let port = port
            .parse::<u16>()
            .ok()
            .filter(|&p| p != 0)
            .ok_or_else(|| format!("`{url}`: `{port}` is not a port 1..65535"))?;
        Ok(Self {
            host: host.to_owned(),
            port,
            tls,
        })
    }
}

impl fmt::Display for BrokerUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scheme = if self.tls { "mqtts" } else { "mqtt" };
        if self.host.contains(':') {
            write!(f, "{scheme}://[{}]:{}", self.host, self.port)
        } else {
            write!(f, "{scheme}://{}:{}", self.host, self.port)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_parse_into_host_port_and_transport() {
        let plain = BrokerUrl::parse("mqtt://broker.example:1883").unwrap();
        assert_eq!(
            plain,
            BrokerUrl {
                host: "broker.example".into(),
                port: 1883,
                tls: false
            }
        );
        let v6 = BrokerUrl::parse("mqtts://[::1]:8883").unwrap();
        assert_eq!((v6.host.as_str(), v6.port, v6.tls), ("::1", 8883, true));
        assert_eq!(v6.to_string(), "mqtts://[::1]:8883");
    }

    #[test]
    fn malformed_urls_say_what_is_wrong() {
        for (url, says) in [
            ("tcp://h:1883", "does not start with"),
            ("mqtt://h", "has no port"),
            ("mqtt://:1883", "no valid host"),
            ("mqtt://h/x:1883", "no valid host"),
            ("mqtt://h:0", "not a port"),
            ("mqtt://h:70000", "not a port"),
            ("mqtt://[::1:1883", "unclosed"),
        ] {
            let e = BrokerUrl::parse(url).unwrap_err();
            assert!(e.contains(says), "{url}: {e}");
        }
    }
}
