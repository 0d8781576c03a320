#pragma once
// Schema fragments of a campaign file's dispersions, correlations, sampling and trade sections,
// built with core/config's option builder; campaigns/campaign_schema.cc plugs them in:
//
//   "dispersions":        DispersionsSchema()         array of variant by "distribution"
//   "correlations":       CorrelationsSchema()        array of {between: [p, q], rank}
//   "correlation_method": CorrelationMethodSchema()   "gaussian_copula" (default) | "iman_conover"
//   "sampling":           SamplingSchema()            {method, runs, seed, scramble, levels, low, high}
//   "trade":              TradeSchema()               {variables: [{pointer, values}]}
//
// Distribution parameters that are quantities of the target field ("0.014 kg/m^3", "2 m/s") are
// declared as JSON here (number in SI or quantity string): their dimension is that of the target
// scenario field, known only once the pointer is resolved, so MakeRunPlan (plan.h) checks them and
// reports the campaign pointer of each bad one. Dimensionless shape parameters (sigma_log, alpha,
// beta, shape, percent, rank) are checked here. See docs/dispersions.md for every field.
//
// ReadPlanSpec turns what these fragments normalised into the typed PlanSpec (plan.h): every
// default comes from the fragments above, none is repeated in code.
#include <nlohmann/json.hpp>

#include "core/config/schema.h"
#include "dispersions/plan.h"

namespace rotorsweep::dispersions {

config::Schema DispersionsSchema();
config::Schema CorrelationsSchema();
config::Schema CorrelationMethodSchema();
config::Schema SamplingSchema();
config::Schema TradeSchema();

/// The typed sections of a campaign normalized with the fragments above (its other keys are not
/// read). Throws nlohmann::json::exception when `normalized_campaign` was not normalized so.
PlanSpec ReadPlanSpec(const nlohmann::json& normalized_campaign);

}  // namespace rotorsweep::dispersions
