#include "snapff/status.h"

const char *sf_status_str(sf_status status)
{
    switch (status) {
    case SF_OK: return "ok";
    case SF_FINISHED: return "finished";
    case SF_E_ARG: return "invalid argument (null pointer, size, count or option)";
    case SF_E_LIMITS: return "physical quantity out of range (or not finite)";
    case SF_E_NUMERIC: return "non-finite coefficient (NaN or infinity)";
    case SF_E_STATE: return "start state from which the bounds cannot be kept";
    }
    return "unknown status";
}

const char *sf_status_name(sf_status status)
{
    switch (status) {
    case SF_OK: return "SF_OK";
    case SF_FINISHED: return "SF_FINISHED";
    case SF_E_ARG: return "SF_E_ARG";
    case SF_E_LIMITS: return "SF_E_LIMITS";
    case SF_E_NUMERIC: return "SF_E_NUMERIC";
    case SF_E_STATE: return "SF_E_STATE";
    }
    return "SF_UNKNOWN";
}
