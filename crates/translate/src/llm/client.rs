//! A blocking client for OpenAI-compatible chat-completions endpoints (OpenAI, vLLM,
//! llama.cpp server, Ollama's `/v1`): `POST {base_url}/chat/completions`.
//!
//! Transient failures (429 and 5xx answers, timeouts) are retried a bounded number of
//! times with exponential backoff; a `Retry-After` header is respected up to the
//! configured cap. Everything else is a clear [`LlmError`] at once: 401/403 (the key),
//! 404 (the URL or the model), an unreachable server, a malformed answer.
//!
//! The API key lives in an [`ApiKey`], whose `Debug` is redacted and which has neither
//! `Display` nor `Serialize`: it only ever leaves the process in the `Authorization`
//! header. Every text that came from the server or names the URL (answers, error
//! bodies, transport errors) has the key and the URL's credentials replaced by
//! `<redacted>` before it reaches an error, and an answer is read up to
//! [`MAX_ANSWER_BYTES`] only.

use std::fmt;
use std::io::Read;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::LlmError;

/// The secret for the `Authorization: Bearer` header. Never printed: its `Debug` is
/// `ApiKey(<redacted>)` and it has no `Display` or `Serialize`.
#[derive(Clone, PartialEq, Eq)]
pub struct ApiKey(String);

impl ApiKey {
    /// Wraps a key.
    pub fn new(key: impl Into<String>) -> Self {
        Self(key.into())
    }

    fn expose(&self) -> &str {
        &self.0
    }
}

impl fmt::Debug for ApiKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ApiKey(<redacted>)")
    }
}

/// Longest answer body read from the server, bytes (8 MiB); a longer one is a
/// [`LlmError::MalformedResponse`].
pub const MAX_ANSWER_BYTES: usize = 8 << 20;

/// What stands in for a secret in any text limp shows.
const REDACTED: &str = "<redacted>";

/// Environment variable naming the endpoint's base URL (`http://localhost:8000/v1`).
pub const ENV_BASE_URL: &str = "LIMP_LLM_BASE_URL";
/// Environment variable naming the model.
pub const ENV_MODEL: &str = "LIMP_LLM_MODEL";
/// Environment variable holding the API key (optional for local servers).
pub const ENV_API_KEY: &str = "LIMP_LLM_API_KEY";

/// Everything the LLM translator and the baseline planners need to talk to a server.
///
/// Built by the edge (the CLI reads the environment and its flags, see
/// [`LlmConfig::from_lookup`]); the library never reads the environment itself.
#[derive(Debug, Clone)]
pub struct LlmConfig {
    /// Base URL of the OpenAI-compatible API, up to and including `/v1`.
    pub base_url: String,
    /// The model name sent with every request.
    pub model: String,
    /// Optional bearer token.
    pub api_key: Option<ApiKey>,
    /// Sampling temperature (the seed uses 0, §A7).
    pub temperature: f64,
    /// Samples per stage; the most frequent valid answer wins (seed §A7: three).
    pub samples: usize,
    /// K, the number of in-context examples for stage 1.
    pub examples: usize,
    /// How many times an invalid answer is re-asked with the corrective prompt.
    pub max_reprompts: usize,
    /// Whole-request timeout.
    pub timeout: Duration,
    /// Retries after the first try, for 429, 5xx and timeouts.
    pub max_retries: u32,
    /// The first backoff delay; doubled on each retry.
    pub backoff: Duration,
    /// Upper bound on any one wait, `Retry-After` included.
    pub max_backoff: Duration,
    /// Ask for all samples at once with the `n` parameter (servers that ignore `n` get
    /// repeated calls for the rest).
    pub use_n: bool,
}

impl LlmConfig {
    /// A configuration with the documented defaults: temperature 0, 3 samples, K = 5,
    /// 2 reprompts, 60 s timeout, 3 retries from 1 s backoff capped at 20 s, `n` on.
    pub fn new(base_url: impl Into<String>, model: impl Into<String>) -> Self {
        Self {
            base_url: base_url.into(),
            model: model.into(),
            api_key: None,
            temperature: 0.0,
            samples: 3,
            examples: 5,
            max_reprompts: 2,
            timeout: Duration::from_secs(60),
            max_retries: 3,
            backoff: Duration::from_secs(1),
            max_backoff: Duration::from_secs(20),
            use_n: true,
        }
    }

    /// Reads `LIMP_LLM_BASE_URL`, `LIMP_LLM_MODEL` and `LIMP_LLM_API_KEY` through
    /// `lookup` (the CLI passes `|name| std::env::var(name).ok()`); explicit values
    /// (flags) win over the looked-up ones. Empty values count as unset.
    pub fn from_lookup(
        lookup: impl Fn(&str) -> Option<String>,
        base_url: Option<String>,
        model: Option<String>,
    ) -> Result<Self, LlmError> {
        let get = |name: &str| lookup(name).filter(|v| !v.trim().is_empty());
        // The flag's value, else the environment's; blank counts as unset.
        let setting = |given: Option<String>, what, env, flag| {
            given
                .filter(|v| !v.trim().is_empty())
                .or_else(|| get(env))
                .ok_or(LlmError::MissingConfig { what, env, flag })
        };
        let base_url = setting(base_url, "base URL", ENV_BASE_URL, "--llm-base-url")?;
        let model = setting(model, "model", ENV_MODEL, "--llm-model")?;
        let mut config = Self::new(base_url, model);
        config.api_key = get(ENV_API_KEY).map(ApiKey::new);
        Ok(config)
    }

    /// `{base_url}/chat/completions`, with one slash between.
    pub fn endpoint(&self) -> String {
        format!("{}/chat/completions", self.base_url.trim_end_matches('/'))
    }
}

/// Who says a chat message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// The system prompt.
    System,
    /// The person (our prompts).
    User,
    /// The model (its earlier answers, when reprompting).
    Assistant,
}

/// One chat message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Message {
    /// Who says it.
    pub role: Role,
    /// What is said.
    pub content: String,
}

impl Message {
    /// A user message.
    pub fn user(content: impl Into<String>) -> Self {
        Self {
            role: Role::User,
            content: content.into(),
        }
    }

    /// An assistant message.
    pub fn assistant(content: impl Into<String>) -> Self {
        Self {
            role: Role::Assistant,
            content: content.into(),
        }
    }
}

#[derive(Serialize)]
struct ChatRequest<'a> {
    model: &'a str,
    messages: &'a [Message],
    temperature: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    n: Option<usize>,
}

#[derive(Deserialize)]
struct ChatResponse {
    choices: Vec<Choice>,
}

#[derive(Deserialize)]
struct Choice {
    message: ChoiceMessage,
}

#[derive(Deserialize)]
struct ChoiceMessage {
    content: Option<String>,
}

/// The chat-completions client.
#[derive(Debug)]
pub struct ChatClient {
    http: reqwest::blocking::Client,
    endpoint: String,
    /// The endpoint as errors show it: credentials redacted.
    shown_endpoint: String,
    /// The key and the URL's user name and password: never shown.
    secrets: Secrets,
    config: LlmConfig,
}

/// The texts that must never be shown: the API key and the base URL's credentials.
struct Secrets(Vec<String>);

impl fmt::Debug for Secrets {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Secrets({} redacted)", self.0.len())
    }
}

impl Secrets {
    fn of(config: &LlmConfig) -> Self {
        let mut secrets: Vec<String> = config
            .api_key
            .iter()
            .map(|k| k.expose().to_owned())
            .collect();
        if let Ok(url) = reqwest::Url::parse(&config.base_url) {
            secrets.extend(url.password().map(str::to_owned));
            secrets.push(url.username().to_owned());
        }
        secrets.retain(|s| !s.is_empty());
        // Longest first, so a secret that contains another is replaced whole.
        secrets.sort_by_key(|s| std::cmp::Reverse(s.len()));
        Self(secrets)
    }

    /// `text` with every secret replaced by `<redacted>`.
    fn redact(&self, text: &str) -> String {
        self.0.iter().fold(text.to_owned(), |text, secret| {
            text.replace(secret, REDACTED)
        })
    }
}

enum Attempt {
    Done(Vec<String>),
    Retry { wait: Duration, error: LlmError },
}

impl ChatClient {
    /// Builds the HTTP client (rustls) for `config`.
    pub fn new(config: &LlmConfig) -> Result<Self, LlmError> {
        if config.model.trim().is_empty() {
            return Err(LlmError::MissingConfig {
                what: "model",
                env: ENV_MODEL,
                flag: "--llm-model",
            });
        }
        let secrets = Secrets::of(config);
        let endpoint = config.endpoint();
        if !(endpoint.starts_with("http://") || endpoint.starts_with("https://")) {
            return Err(LlmError::BadBaseUrl {
                url: secrets.redact(&config.base_url),
            });
        }
        let shown_endpoint = secrets.redact(&endpoint);
        let http = reqwest::blocking::Client::builder()
            .timeout(config.timeout)
            .connect_timeout(config.timeout)
            .build()
            .map_err(|e| LlmError::Transport {
                url: shown_endpoint.clone(),
                reason: secrets.redact(&e.to_string()),
            })?;
        Ok(Self {
            http,
            endpoint,
            shown_endpoint,
            secrets,
            config: config.clone(),
        })
    }

    /// The configuration this client was built from.
    pub fn config(&self) -> &LlmConfig {
        &self.config
    }

    /// Asks for `n` completions of the conversation `messages` and returns their texts
    /// in the server's order. With `use_n` one request asks for all of them; servers
    /// that return fewer choices get further requests for the rest.
    pub fn complete(&self, messages: &[Message], n: usize) -> Result<Vec<String>, LlmError> {
        let mut answers = Vec::with_capacity(n);
        while answers.len() < n {
            let want = if self.config.use_n {
                n - answers.len()
            } else {
                1
            };
            let got = self.request(messages, want)?;
            answers.extend(got);
        }
        answers.truncate(n);
        Ok(answers)
    }

    fn request(&self, messages: &[Message], n: usize) -> Result<Vec<String>, LlmError> {
        let body = ChatRequest {
            model: &self.config.model,
            messages,
            temperature: self.config.temperature,
            n: (n > 1).then_some(n),
        };
        let mut attempt: u32 = 0;
        loop {
            match self.attempt(&body, attempt)? {
                Attempt::Done(texts) => return Ok(texts),
                Attempt::Retry { wait, error } => {
                    if attempt >= self.config.max_retries {
                        return Err(LlmError::RetriesExhausted {
                            attempts: attempt + 1,
                            last: Box::new(error),
                        });
                    }
                    std::thread::sleep(wait);
                    attempt += 1;
                }
            }
        }
    }

    fn backoff(&self, attempt: u32) -> Duration {
        let factor = 2u32.saturating_pow(attempt.min(16));
        self.config
            .backoff
            .saturating_mul(factor)
            .min(self.config.max_backoff)
    }

    fn attempt(&self, body: &ChatRequest<'_>, attempt: u32) -> Result<Attempt, LlmError> {
        let mut request = self.http.post(&self.endpoint).json(body);
        if let Some(key) = &self.config.api_key {
            request = request.bearer_auth(key.expose());
        }
        let response = match request.send() {
            Ok(response) => response,
            Err(e) if e.is_timeout() => {
                return Ok(Attempt::Retry {
                    wait: self.backoff(attempt),
                    error: LlmError::Timeout {
                        url: self.shown_endpoint.clone(),
                        seconds: self.config.timeout.as_secs_f64(),
                    },
                });
            }
            Err(e) if e.is_connect() => {
                return Err(LlmError::Unreachable {
                    url: self.shown_endpoint.clone(),
                    reason: self.secrets.redact(&source_chain(&e)),
                });
            }
            Err(e) => {
                return Err(LlmError::Transport {
                    url: self.shown_endpoint.clone(),
                    reason: self.secrets.redact(&source_chain(&e)),
                });
            }
        };
        let status = response.status().as_u16();
        let retry_after = response
            .headers()
            .get(reqwest::header::RETRY_AFTER)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s >= 0.0)
            .map(Duration::from_secs_f64);
        let mut body = Vec::new();
        let limit = u64::try_from(MAX_ANSWER_BYTES)
            .unwrap_or(u64::MAX)
            .saturating_add(1);
        match response.take(limit).read_to_end(&mut body) {
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                return Ok(Attempt::Retry {
                    wait: self.backoff(attempt),
                    error: LlmError::Timeout {
                        url: self.shown_endpoint.clone(),
                        seconds: self.config.timeout.as_secs_f64(),
                    },
                });
            }
            Err(e) => {
                return Err(LlmError::Transport {
                    url: self.shown_endpoint.clone(),
                    reason: self.secrets.redact(&source_chain(&e)),
                });
            }
        }
        let text = self.secrets.redact(&String::from_utf8_lossy(&body));
        if body.len() > MAX_ANSWER_BYTES {
            return Err(LlmError::MalformedResponse {
                reason: format!("the answer is longer than {MAX_ANSWER_BYTES} bytes"),
                excerpt: excerpt(&text),
            });
        }
        match status {
            200..=299 => parse_choices(&text).map(Attempt::Done),
            401 | 403 => Err(LlmError::Unauthorized {
                status,
                message: server_message(&text),
            }),
            404 => Err(LlmError::NotFound {
                url: self.shown_endpoint.clone(),
                model: self.config.model.clone(),
                message: server_message(&text),
            }),
            429 | 500..=599 => {
                let wait = retry_after
                    .map_or_else(|| self.backoff(attempt), |d| d.min(self.config.max_backoff));
                Ok(Attempt::Retry {
                    wait,
                    error: LlmError::Status {
                        status,
                        message: server_message(&text),
                    },
                })
            }
            _ => Err(LlmError::Status {
                status,
                message: server_message(&text),
            }),
        }
    }
}

fn parse_choices(text: &str) -> Result<Vec<String>, LlmError> {
    let response: ChatResponse =
        serde_json::from_str(text).map_err(|e| LlmError::MalformedResponse {
            reason: e.to_string(),
            excerpt: excerpt(text),
        })?;
    if response.choices.is_empty() {
        return Err(LlmError::MalformedResponse {
            reason: "no choices in the answer".into(),
            excerpt: excerpt(text),
        });
    }
    response
        .choices
        .into_iter()
        .map(|c| {
            c.message
                .content
                .ok_or_else(|| LlmError::MalformedResponse {
                    reason: "a choice without message content".into(),
                    excerpt: excerpt(text),
                })
        })
        .collect()
}

/// The server's own error message (`{"error": {"message": ...}}`), else a short excerpt.
fn server_message(text: &str) -> String {
    let parsed: Option<serde_json::Value> = serde_json::from_str(text).ok();
    let message = parsed.as_ref().and_then(|v| {
        v.pointer("/error/message")
            .or_else(|| v.get("error"))
            .or_else(|| v.get("message"))
            .and_then(|m| m.as_str())
            .map(str::to_owned)
    });
    message.unwrap_or_else(|| excerpt(text))
}

fn excerpt(text: &str) -> String {
    const MAX: usize = 200;
    let text = text.trim();
    if text.chars().count() <= MAX {
        text.to_owned()
    } else {
        let cut: String = text.chars().take(MAX).collect();
        format!("{cut}...")
    }
}

fn source_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "tests")]
mod tests {
    use super::*;

    #[test]
    fn api_key_debug_is_redacted() {
        let mut config = LlmConfig::new("http://127.0.0.1:1/v1", "m");
        config.api_key = Some(ApiKey::new("sk-secret-123"));
        let shown = format!("{config:?}");
        assert!(!shown.contains("sk-secret-123"), "{shown}");
        assert!(shown.contains("ApiKey(<redacted>)"));
    }

    #[test]
    fn flags_win_over_environment_and_empty_counts_as_unset() {
        let env = |name: &str| match name {
            ENV_BASE_URL => Some("http://env/v1".to_owned()),
            ENV_MODEL => Some(String::new()),
            ENV_API_KEY => Some("k".to_owned()),
            _ => None,
        };
        let err = LlmConfig::from_lookup(env, None, None).unwrap_err();
        assert!(err.to_string().contains("LIMP_LLM_MODEL"), "{err}");
        let config =
            LlmConfig::from_lookup(env, Some("http://flag/v1/".into()), Some("m".into())).unwrap();
        assert_eq!(config.endpoint(), "http://flag/v1/chat/completions");
        assert_eq!(config.model, "m");
        assert!(config.api_key.is_some());
    }

    #[test]
    fn backoff_doubles_and_is_capped() {
        let mut config = LlmConfig::new("http://127.0.0.1:1/v1", "m");
        config.backoff = Duration::from_millis(100);
        config.max_backoff = Duration::from_millis(350);
        let client = ChatClient::new(&config).unwrap();
        assert_eq!(client.backoff(0), Duration::from_millis(100));
        assert_eq!(client.backoff(1), Duration::from_millis(200));
        assert_eq!(client.backoff(2), Duration::from_millis(350));
        assert_eq!(client.backoff(40), Duration::from_millis(350));
    }

    #[test]
    fn server_messages_are_extracted() {
        assert_eq!(
            server_message(r#"{"error":{"message":"bad key"}}"#),
            "bad key"
        );
        assert_eq!(
            server_message(r#"{"error":"model not found"}"#),
            "model not found"
        );
        assert_eq!(server_message("plain text"), "plain text");
        assert!(excerpt(&"x".repeat(500)).ends_with("..."));
    }
}
