"""Where the instruments sit: the names of the sensor sites on the descent module (the ``site``
elements of models/huygens.xml), as a plain tuple that the sensor specs and the 6-DoF model share."""

#: Sensor sites of the descent module, in the order the 6-DoF truth writes their columns.
SENSOR_SITES = ("hasi_servo", "hasi_piezo", "casu", "rasu", "ssp_penetrometer", "ssp_acci", "rau_1", "rau_2",
                "disr", "api_s", "api_v")
