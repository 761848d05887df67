cooptraj_add_unit_test(test_pcap_reader SOURCES test_pcap_reader.cpp LIBS cooptraj::capture)
cooptraj_add_unit_test(test_pcap_writer SOURCES test_pcap_writer.cpp LIBS cooptraj::capture)
