#pragma once
/// @file
/// The model component: request and response types, the `ModelClient` concept, the retry policy,
/// the OpenAI wire format, record and replay, and the libcurl clients' declarations
/// (`openai_client` and `openai_embedder` need the `bimanual::openai` target at link time).

#include <bimanual/model/cassette.hpp>
#include <bimanual/model/any_client.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/model/data_url.hpp>
#include <bimanual/model/error.hpp>
#include <bimanual/model/openai.hpp>
#include <bimanual/model/openai_wire.hpp>
#include <bimanual/model/retry.hpp>
