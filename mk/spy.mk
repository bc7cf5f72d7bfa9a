# lcm-spy and other LCM Java tools on ARMCHAIR's messages (issue 15; README "Watching LCM
# traffic"): needs liblcm-java and a JDK (default-jdk-headless), both in scripts/setup.sh.
#   make types-jar   build/armchair_types.jar: lcm-gen -j of lcm_types/*.lcm, compiled
#                    against /usr/share/java/lcm.jar; plus build/java/tools/LogDecode.class
#                    (tools/java/LogDecode.java: a log decoded headless by fingerprint)
LCM_JAR ?= /usr/share/java/lcm.jar
TYPES_JAR := $(BUILD)/armchair_types.jar
JAVA_DIR := $(BUILD)/java

$(TYPES_JAR): $(LCM_FILES) tools/java/LogDecode.java
	@test -f $(LCM_JAR) || { echo "types-jar: $(LCM_JAR) missing (make setup installs liblcm-java)"; exit 1; }
	@command -v javac >/dev/null || { echo "types-jar: no javac (make setup installs default-jdk-headless)"; exit 1; }
	rm -rf $(JAVA_DIR) && mkdir -p $(JAVA_DIR)/src $(JAVA_DIR)/classes $(JAVA_DIR)/tools
	lcm-gen -j --jpath $(JAVA_DIR)/src $(LCM_FILES)
	javac -nowarn -encoding UTF-8 -cp $(LCM_JAR) -d $(JAVA_DIR)/classes \
	    $$(find $(JAVA_DIR)/src -name '*.java' | sort)
	javac -nowarn -cp $(LCM_JAR) -d $(JAVA_DIR)/tools tools/java/LogDecode.java
	jar cf $@.tmp -C $(JAVA_DIR)/classes . && mv $@.tmp $@

types-jar: $(TYPES_JAR)

.PHONY: types-jar

# The suite "tools" decodes a mission log through the jar.
test-run: $(TYPES_JAR)
