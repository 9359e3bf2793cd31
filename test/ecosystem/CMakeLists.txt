# Label `ecosystem` (docs/PLUGIN.md): controllers of one's own in Python and in C++ (the latter
# built from outside the source tree against the installed package), the Python run reader, the
# Foxglove MCAP export. LCM ports 17950-17959.
foreach(case IN ITEMS
    "python_controller_holds_station python_controller 17950"
    "cpp_controller_from_the_installed_package_holds_station cpp_controller 17951"
    "python_reader_gives_the_csv_export_final_object_pose reader 17952"
    "mcap_round_trip_counts_and_object_pose mcap 17953"
    "bad_controller_option_and_a_crashing_controller_are_named bad_controller 17954"
    "python_controller_on_an_authenticated_bus python_auth 17955")
  separate_arguments(parts UNIX_COMMAND "${case}")
  list(GET parts 0 name)
  list(GET parts 1 what)
  list(GET parts 2 port)
  uvms_process_test(ecosystem ${name} ecosystem_test.sh ${what} ${port} TIMEOUT 300)
endforeach()
