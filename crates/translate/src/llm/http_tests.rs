//! The LLM translator against a real HTTP server on loopback that replays recorded
//! chat-completion answers (`fixtures/llm/recorded/`) and injects faults.
#![allow(clippy::unwrap_used, reason = "tests")]

use super::test_server as server;

use std::time::{Duration, Instant};

use crate::llm::baselines::{self, Baseline};
use crate::llm::{
    ApiKey, ChatClient, ExampleBank, ExampleIndex, LlmConfig, LlmError, LlmTranslator,
    MAX_ANSWER_BYTES, VerificationType, prompts,
};
use server::Server;

const INSTRUCTION: &str = "put the blue mug on the kitchen table";
const KEY: &str = "sk-test-secret-0123456789";
const WINNER: &str = "F(near[blue_mug] & F(pick[blue_mug] & F(near[kitchen_table] & F release[blue_mug, kitchen_table])))";

fn config(server: &Server) -> LlmConfig {
    let mut config = LlmConfig::new(server.base_url.clone(), "gpt-4-0613");
    config.api_key = Some(ApiKey::new(KEY));
    config.backoff = Duration::from_millis(20);
    config.max_backoff = Duration::from_millis(500);
    config.timeout = Duration::from_secs(10);
    config
}

fn translator(config: &LlmConfig) -> LlmTranslator {
    LlmTranslator::new(config).unwrap()
}

#[test]
fn two_stages_send_the_expected_requests_and_the_mode_wins() {
    let server = Server::replay("two_stage");
    let config = config(&server);
    let t = translator(&config).translate(INSTRUCTION).unwrap();
    let requests = server.requests();
    assert_eq!(requests.len(), 2, "one request per stage, n = 3");

    // Every request: POST /v1/chat/completions, bearer key, model, temperature 0, n 3.
    for r in &requests {
        assert_eq!(r.method, "POST");
        assert_eq!(r.path, "/v1/chat/completions");
        assert_eq!(
            r.header("authorization"),
            Some(format!("Bearer {KEY}").as_str())
        );
        let body = r.json();
        assert_eq!(body["model"], "gpt-4-0613");
        assert_eq!(body["temperature"], 0.0);
        assert_eq!(body["n"], 3);
        assert!(
            !r.body.contains(KEY),
            "the key must only travel in the header"
        );
    }

    // Stage 1: the K = 5 examples nearest the instruction, most similar last.
    let index = ExampleIndex::lexical(ExampleBank::builtin().unwrap());
    let nearest = index.nearest(INSTRUCTION, 5).unwrap();
    assert_eq!(
        nearest[0].0.id, "ex005",
        "`put the blue cup in the sink` is the closest example"
    );
    let ordered: Vec<_> = nearest.iter().rev().map(|(e, _)| *e).collect();
    let stage1 = &requests[0].messages();
    assert_eq!(stage1.len(), 1);
    assert_eq!(stage1[0].0, "user");
    assert_eq!(stage1[0].1, prompts::stage1(INSTRUCTION, &ordered));
    assert!(stage1[0].1.contains(
        "Input_instruction: put the blue cup in the sink\nOutput: F ( blue_cup & F sink )\n\
         Input_instruction: put the blue mug on the kitchen table\nOutput:"
    ));
    assert_eq!(
        t.stage1.examples,
        ordered.iter().map(|e| e.id.clone()).collect::<Vec<_>>()
    );
    assert_eq!(t.stage1.winner, "F(blue_mug & F kitchen_table)");
    assert_eq!(t.stage1.votes, 2);

    // Stage 2: Listing 2 verbatim with the instruction and stage 1's winner.
    let stage2 = &requests[1].messages();
    assert_eq!(stage2.len(), 1);
    let listing2 = include_str!("prompts/stage2.txt");
    let expected = listing2
        .trim_end()
        .replace("<given_instruction>", INSTRUCTION)
        .replace("<stage1_ltl_response>", "F(blue_mug & F kitchen_table)");
    assert_eq!(stage2[0].1, expected);
    assert!(stage2[0].1.starts_with(
        "You are an LLM for robot planning that understands operators involved with Linear Temporal Logic (LTL), \
         such as F, G, U, &, |, ~, etc."
    ));
    assert!(stage2[0].1.ends_with(
        "Input_instruction: put the blue mug on the kitchen table\nInput_ltl: F(blue_mug & F kitchen_table)\nOutput:"
    ));

    // The mode: two of three answers agree once printed canonically.
    assert_eq!(t.stage2.winner, WINNER);
    assert_eq!(t.stage2.votes, 2);
    assert_eq!(t.formula.to_string(), WINNER);
    assert_eq!(t.stage2.samples.len(), 3);
    assert!(
        t.stage2
            .samples
            .iter()
            .all(|s| s.error.is_none() && s.answers.len() == 1)
    );

    // Neither the result nor the configuration shows the key.
    let json = serde_json::to_string(&t).unwrap();
    assert!(
        !json.contains(KEY)
            && !format!("{t:?}").contains(KEY)
            && !format!("{config:?}").contains(KEY)
    );
}

#[test]
fn a_server_that_ignores_n_gets_repeated_calls() {
    let server = Server::replay("ignores_n");
    let mut config = config(&server);
    config.use_n = false;
    let t = translator(&config).translate(INSTRUCTION).unwrap();
    let requests = server.requests();
    assert_eq!(requests.len(), 6);
    assert!(requests.iter().all(|r| r.json().get("n").is_none()));
    assert_eq!(t.stage1.winner, "F(blue_mug & F kitchen_table)");
    // Stage 2: the descriptor version got two of three votes.
    assert_eq!(t.stage2.votes, 2);
    assert!(
        t.stage2.winner.contains("kitchen_table::isnextto(window)"),
        "{}",
        t.stage2.winner
    );
}

#[test]
fn invalid_answers_are_reasked_with_listing_3() {
    let server = Server::replay("invalid_then_fixed");
    let t = translator(&config(&server)).translate(INSTRUCTION).unwrap();
    let requests = server.requests();
    assert_eq!(
        requests.len(),
        4,
        "stage 1, stage 2, two corrective reprompts"
    );

    let unknown = "Output: F ( near[blue_mug] & F ( grab[blue_mug] & F ( near[kitchen_table] & F release[blue_mug, kitchen_table] ) ) )";
    let reprompt = requests[2].messages();
    assert_eq!(reprompt.len(), 3);
    assert_eq!(reprompt[0], requests[1].messages()[0]);
    assert_eq!(reprompt[1], ("assistant".to_owned(), unknown.to_owned()));
    assert_eq!(reprompt[2].0, "user");
    assert_eq!(
        reprompt[2].1,
        format!(
            "There was a mistake with your output LTL formula: Error with Syntax Verification! Consider the \
             clarification feedback and regenerate the correct output for the Input_instruction. Make sure to \
             adhere to all rules and instructions in your original prompt!\nprevious_output:{unknown}\n\
             error_clarification: `F ( near[blue_mug] & F ( grab[blue_mug] & F ( near[kitchen_table] & F \
             release[blue_mug, kitchen_table] ) ) )` is not a valid formula: unknown skill `grab`: expected one \
             of near, pick, release at 25..29\ncorrect_output:"
        )
    );
    assert_eq!(
        requests[2].json()["n"],
        serde_json::Value::Null,
        "a reprompt asks for one answer"
    );

    let unbalanced = requests[3].messages();
    assert!(
        unbalanced[2]
            .1
            .contains("error_clarification: `F ( near[blue_mug]"),
        "{}",
        unbalanced[2].1
    );
    assert!(
        unbalanced[2].1.contains("expected `)` to close `(`"),
        "{}",
        unbalanced[2].1
    );

    assert_eq!(t.stage2.winner, WINNER);
    assert_eq!(t.stage2.votes, 2);
    assert_eq!(t.stage2.samples[0].answers.len(), 2);
    assert_eq!(t.stage2.samples[2].answers.len(), 1);
}

#[test]
fn answers_that_stay_invalid_end_in_an_error_quoting_the_last_one() {
    let server = Server::replay("never_valid");
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    assert_eq!(
        server.requests().len(),
        2 + 3 * 2,
        "two reprompts for each of three samples"
    );
    let text = err.to_string();
    assert!(matches!(err, LlmError::NoValidAnswer { .. }));
    assert!(
        text.contains("no valid stage 2 formula after 2 corrective reprompt(s)"),
        "{text}"
    );
    assert!(
        text.contains("last answer `F ( near[blue_mug] & F grab[blue_mug]`"),
        "{text}"
    );
    assert!(text.contains("unknown skill `grab`"), "{text}");
}

#[test]
fn a_500_is_retried() {
    let server = Server::replay("server_error_then_ok");
    let t = translator(&config(&server)).translate(INSTRUCTION).unwrap();
    assert_eq!(server.requests().len(), 3);
    assert_eq!(
        server.requests()[0].body,
        server.requests()[1].body,
        "the retry resends the same request"
    );
    assert_eq!(t.stage2.winner, WINNER);
}

#[test]
fn a_429_waits_for_retry_after_then_succeeds() {
    let server = Server::replay("rate_limited_then_ok");
    let start = Instant::now();
    let t = translator(&config(&server)).translate(INSTRUCTION).unwrap();
    assert!(
        start.elapsed() >= Duration::from_millis(200),
        "Retry-After: 0.2 was respected"
    );
    assert_eq!(server.requests().len(), 3);
    assert_eq!(t.stage2.votes, 3);
}

#[test]
fn retries_are_bounded_and_retry_after_is_capped() {
    let replies = (0..3)
        .map(|_| {
            server::Reply::raw(503, r#"{"error":{"message":"overloaded"}}"#)
                .header("Retry-After", "3600")
        })
        .collect();
    let server = Server::start(replies);
    let mut config = config(&server);
    config.max_retries = 2;
    config.max_backoff = Duration::from_millis(50);
    let start = Instant::now();
    let err = translator(&config).translate(INSTRUCTION).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "Retry-After was capped"
    );
    assert_eq!(server.requests().len(), 3);
    assert_eq!(
        err.to_string(),
        "gave up after 3 attempts: the LLM server answered HTTP 503: overloaded"
    );
}

#[test]
fn a_slow_reply_times_out() {
    let server = Server::replay("slow");
    let mut config = config(&server);
    config.timeout = Duration::from_millis(300);
    config.max_retries = 1;
    let err = translator(&config).translate(INSTRUCTION).unwrap_err();
    assert_eq!(server.requests().len(), 2);
    let text = err.to_string();
    assert!(
        text.starts_with("gave up after 2 attempts: the LLM server at http://127.0.0.1:"),
        "{text}"
    );
    assert!(
        text.ends_with("/v1/chat/completions did not answer within 0.3 s"),
        "{text}"
    );
}

#[test]
fn malformed_json_is_a_clear_error() {
    let server = Server::replay("malformed");
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    assert!(matches!(err, LlmError::MalformedResponse { .. }));
    let text = err.to_string();
    assert!(
        text.starts_with("malformed answer from the LLM server (EOF while parsing"),
        "{text}"
    );
    assert!(text.contains(r#"{"id": "chatcmpl-x""#), "{text}");
}

#[test]
fn unauthorized_and_not_found_name_what_to_fix_without_the_key() {
    let server = Server::replay("unauthorized");
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "the LLM server refused the request (HTTP 401: Incorrect API key provided.); check LIMP_LLM_API_KEY"
    );
    assert_eq!(server.requests().len(), 1, "401 is not retried");

    let server = Server::replay("model_not_found");
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("answered 404 for http://127.0.0.1:"),
        "{text}"
    );
    assert!(
        text.contains("with model `gpt-4-0613` (The model `gpt-5-imaginary` does not exist)"),
        "{text}"
    );
    assert!(
        text.contains("LIMP_LLM_BASE_URL") && !text.contains(KEY),
        "{text}"
    );
}

#[test]
fn an_unreachable_server_is_a_clear_error() {
    // Bind and drop a listener: nothing listens on that port any more.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let config = LlmConfig::new(format!("http://127.0.0.1:{port}/v1"), "m");
    let err = translator(&config).translate(INSTRUCTION).unwrap_err();
    assert!(matches!(err, LlmError::Unreachable { .. }), "{err:?}");
    assert!(err.to_string().starts_with(&format!(
        "cannot reach the LLM server at http://127.0.0.1:{port}/v1/chat/completions"
    )));
}

#[test]
fn a_key_the_server_echoes_is_redacted() {
    let echo = format!(r#"{{"error": {{"message": "bad header Authorization: Bearer {KEY}"}}}}"#);
    let server = Server::start(vec![server::Reply::raw(401, &echo)]);
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    let text = err.to_string();
    assert!(!text.contains(KEY), "{text}");
    assert!(text.contains("Bearer <redacted>"), "{text}");
    // An answer that echoes it is redacted before it is parsed or quoted.
    let server = Server::start(vec![
        server::Reply::raw(200, &format!("{{\"id\": \"{KEY}\""));
        4
    ]);
    let text = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err()
        .to_string();
    assert!(!text.contains(KEY) && text.contains("<redacted>"), "{text}");
}

#[test]
fn url_credentials_are_never_shown() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let config = LlmConfig::new(format!("http://alice:hunter2@127.0.0.1:{port}/v1"), "m");
    let err = translator(&config).translate(INSTRUCTION).unwrap_err();
    let text = format!("{err} {err:?}");
    assert!(matches!(err, LlmError::Unreachable { .. }), "{text}");
    assert!(
        !text.contains("hunter2") && !text.contains("alice"),
        "{text}"
    );
    assert!(
        text.contains("http://<redacted>:<redacted>@127.0.0.1"),
        "{text}"
    );
    let config = LlmConfig::new("ftp://alice:hunter2@example.org/v1", "m");
    let text = ChatClient::new(&config).unwrap_err().to_string();
    assert!(!text.contains("hunter2"), "{text}");
}

#[test]
fn an_answer_longer_than_the_cap_is_refused() {
    let huge = format!(
        "{{\"choices\": [{{\"message\": {{\"content\": \"{}\"}}}}]}}",
        "x".repeat(MAX_ANSWER_BYTES)
    );
    let server = Server::start(vec![server::Reply::raw(200, &huge)]);
    let err = translator(&config(&server))
        .translate(INSTRUCTION)
        .unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, LlmError::MalformedResponse { .. }), "{text}");
    assert!(
        text.contains("the answer is longer than 8388608 bytes"),
        "{text}"
    );
    assert!(text.len() < 1000, "{} bytes", text.len());
}

#[test]
fn revise_reprompts_stage_2_with_the_verification_type_and_clarification() {
    let server = Server::replay("dialog_referent_fix");
    let translator = translator(&config(&server));
    let t = translator.translate(INSTRUCTION).unwrap();
    let revised = translator
        .revise(
            &t,
            VerificationType::Referent,
            "the table is the one next to the window",
        )
        .unwrap();
    let requests = server.requests();
    assert_eq!(requests.len(), 3);
    let messages = requests[2].messages();
    assert_eq!(messages[0], requests[1].messages()[0]);
    assert_eq!(messages[1], ("assistant".to_owned(), WINNER.to_owned()));
    assert_eq!(
        messages[2].1,
        prompts::corrective(
            VerificationType::Referent,
            WINNER,
            "the table is the one next to the window"
        )
    );
    assert!(messages[2].1.contains("Error with Referent Verification!"));
    assert!(
        revised
            .formula
            .to_string()
            .contains("kitchen_table::isnextto(window)")
    );
    assert_eq!(
        revised.corrections,
        vec![(
            "Referent Verification".to_owned(),
            "the table is the one next to the window".to_owned()
        )]
    );
    assert_eq!(revised.stage1, t.stage1);
}

#[test]
fn saycan_baseline_votes_on_step_lists_and_gives_a_sequencing_formula() {
    let server = Server::replay("saycan");
    let client = ChatClient::new(&config(&server)).unwrap();
    let plan = baselines::plan(&client, Baseline::SayCan, INSTRUCTION).unwrap();
    let requests = server.requests();
    assert_eq!(requests.len(), 1);
    assert_eq!(requests[0].messages()[0].1, prompts::saycan(INSTRUCTION));
    assert!(
        requests[0].messages()[0]
            .1
            .ends_with("Input_instruction: put the blue mug on the kitchen table\nOutput:")
    );
    assert_eq!(plan.votes, 2);
    assert_eq!(plan.steps.len(), 4);
    assert_eq!(plan.formula().unwrap().to_string(), WINNER);
}

#[test]
fn cap_baseline_reasks_a_program_outside_the_language() {
    let server = Server::replay("cap");
    let client = ChatClient::new(&config(&server)).unwrap();
    let plan = baselines::plan(&client, Baseline::CodeAsPolicies, INSTRUCTION).unwrap();
    let requests = server.requests();
    assert_eq!(requests.len(), 2);
    assert!(
        requests[0].messages()[0]
            .1
            .ends_with("\n#put the blue mug on the kitchen table")
    );
    let reprompt = requests[1].messages();
    assert!(
        reprompt[2]
            .1
            .contains("error_clarification: line 1: unsupported statement `while True:`"),
        "{}",
        reprompt[2].1
    );
    assert_eq!(plan.votes, 3);
    assert_eq!(plan.formula().unwrap().to_string(), WINNER);
}
