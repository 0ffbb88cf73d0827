#include <sens/models/shuttle_reentry.hpp>
#include <sens/plugin/define.hpp>

extern const char sens_model_source_shuttle_reentry[];
SENS_DEFINE_MODEL_PLUGIN(sens::models::ShuttleReentry, sens_model_source_shuttle_reentry,
                         "sens::models::ShuttleReentry")
