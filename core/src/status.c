#include "snapff/status.h"

const char *sf_status_str(sf_status status)
{
    switch (status) {
    case SF_OK: return "ok";
    case SF_FINISHED: return "finished";
    case SF_E_ARG: return "invalid argument (null pointer, size, count or option)";
    case SF_E_LIMITS: return "physical quantity out of range (or not finite)";
    case SF_E_NUMERIC: return "non-finite coefficient (NaN or infinity)";
    }
    return "unknown status";
}
